// clshade — the one way the host runs work on several threads (rasterizer, reference, loaders).
#pragma once

#include <exception>
#include <thread>
#include <vector>

namespace clshade {

// The thread count to use for `requested` (<= 0: every hardware thread), at most 256.
int resolve_threads(int requested);

// Runs fn(t) for t = 0 … threads−1, t = 0 on the calling thread, and waits for all of them.
// An exception thrown by any fn(t) is rethrown after every thread has finished, the lowest t's
// first, so a failure is reported deterministically and no thread outlives the call.
template <typename Fn>
void parallel_run(int threads, Fn&& fn) {
    if (threads <= 1) {
        fn(0);
        return;
    }
    std::vector<std::exception_ptr> errors(static_cast<size_t>(threads));
    std::vector<std::thread> pool;
    pool.reserve(static_cast<size_t>(threads - 1));
    for (int t = 1; t < threads; ++t)
        pool.emplace_back([&fn, &errors, t] {
            try {
                fn(t);
            } catch (...) {
                errors[static_cast<size_t>(t)] = std::current_exception();
            }
        });
    try {
        fn(0);
    } catch (...) {
        errors[0] = std::current_exception();
    }
    for (auto& th : pool) th.join();
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
}

}  // namespace clshade
