// Linked into every test executable: the caches the tests build go inside the build tree, not
// the user's home (PoCL's kernel cache and clshade's program-binary cache). A value already in
// the environment wins. Processes the tests start (the clshade binary) inherit these.
#include <cstdlib>

namespace {

struct TestCaches {
    TestCaches() {
        ::setenv("POCL_CACHE_DIR", CLSHADE_TEST_POCL_CACHE, 0);
        ::setenv("CLSHADE_CACHE_DIR", CLSHADE_TEST_PROGRAM_CACHE, 0);
    }
} const test_caches;

}  // namespace
