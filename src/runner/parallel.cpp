// Parallel: see formsim/runner/parallel.hpp.
#include "formsim/runner/parallel.hpp"

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>

#include "formsim/core/diagnostics.hpp"

namespace formsim::runner {

struct Parallel::Arena {
  explicit Arena(int threads) : arena(threads) {}
  mutable tbb::task_arena arena;
};

int Parallel::AvailableCores() { return std::max(1, tbb::info::default_concurrency()); }

Parallel::Parallel(int threads) { SetThreads(threads); }

void Parallel::SetThreads(int threads) {
  FORMSIM_ASSERT(threads >= 0, "Parallel: thread count must be >= 0");
  threads_ = threads > 0 ? threads : AvailableCores();
  arena_.reset();
  if (threads_ > 1) arena_ = std::make_unique<Arena>(threads_);
}

Parallel::~Parallel() = default;

void Parallel::For(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body, std::size_t grain,
                   double index_s) const {
  if (n == 0) return;
  if (!arena_ || n <= grain || (index_s > 0.0 && static_cast<double>(n) * index_s < kMinParallelWorkS)) {
    body(0, n);
    return;
  }
  arena_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, std::max<std::size_t>(1, grain)),
                      [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
  });
}

void Parallel::Execute(const std::function<void()>& f) const {
  if (!arena_) {
    f();
    return;
  }
  arena_->arena.execute(f);
}

}  // namespace formsim::runner
