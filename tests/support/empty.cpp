// Keeps clshade_test_support non-empty when tests/support/ holds nothing else.
