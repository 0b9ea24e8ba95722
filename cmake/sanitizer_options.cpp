// clshade — the sanitizer runtimes' default options for the sanitizer builds (CMakePresets.json:
// asan-ubsan, tsan; docs/reliability.md). Linked into every executable of a build with
// CLSHADE_SANITIZE set, so tests, the `clshade` binary the CLI tests start and a user's run all
// use the same settings, and the LSan suppressions (scripts/sanitizers/lsan.supp) apply without
// any environment. The *_OPTIONS environment variables still override each of them.
extern "C" {

// Every UBSan report ends the program with a stack (the build also passes -fno-sanitize-recover).
const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }

#ifdef CLSHADE_LSAN_SUPPRESSIONS
const char* __lsan_default_options() {
    return "suppressions=" CLSHADE_LSAN_SUPPRESSIONS ":print_suppressions=0";
}
#endif

#ifdef CLSHADE_TSAN_SUPPRESSIONS
const char* __tsan_default_options() {
    return "suppressions=" CLSHADE_TSAN_SUPPRESSIONS ":second_deadlock_stack=1:history_size=4";
}
#endif
}
