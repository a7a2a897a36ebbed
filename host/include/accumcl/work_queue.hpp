// A small bounded thread pool whose results come back in submission order:
// `accumcl resample` decodes input frames on one and writes output frames on
// another (docs/resample.md, "Streaming").
//
//   WorkQueue<Image> q(threads, capacity);
//   while (more && !q.full()) q.submit([j] { return read_image(path(j)); });
//   Image first = q.next();   // the oldest task's result; rethrows its exception
//
// The bound: at most `capacity` tasks are IN FLIGHT, that is submitted and
// their result not yet taken by next(): queued, running, or done and holding
// their result. A task (with what it captured) is destroyed before its result
// is published, so at most `capacity` tasks and results exist at once, and at
// most min(threads, capacity) tasks run at once. submit() on a full queue is
// a programming error (std::logic_error): the consumer takes a result first.
//
// Threads: submit(), next(), finish() and the queries belong to one consumer
// thread; the tasks run on the workers. A task's exception is stored and
// rethrown, with its type, by the next() that takes its result.
//
// Destruction never leaves a thread running and never calls std::terminate:
// the tasks not yet started are destroyed without running, the running ones
// are waited for, and every worker is joined. The same happens when the
// constructor fails to start a thread part-way (the std::system_error is then
// rethrown).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <future>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace accumcl {

template <class T>
class WorkQueue {
 public:
  // threads >= 1 workers, capacity >= 1 tasks in flight (std::invalid_argument
  // otherwise). Throws std::system_error when a thread cannot be started.
  WorkQueue(int threads, std::size_t capacity) : capacity_(capacity) {
    if (threads < 1 || capacity < 1)
      throw std::invalid_argument("WorkQueue: threads and capacity must be at least 1");
    workers_.reserve(static_cast<std::size_t>(threads));
    try {
      for (int i = 0; i < threads; ++i) workers_.emplace_back([this] { work(); });
    } catch (...) {
      stop();
      throw;
    }
  }
  WorkQueue(const WorkQueue&) = delete;
  WorkQueue& operator=(const WorkQueue&) = delete;
  ~WorkQueue() { stop(); }

  std::size_t capacity() const { return capacity_; }
  std::size_t in_flight() const { return results_.size(); }
  bool full() const { return results_.size() >= capacity_; }
  bool empty() const { return results_.empty(); }
  // True when the oldest task in flight is done: next() would not wait.
  bool ready() const {
    return !results_.empty() &&
           results_.front().wait_for(std::chrono::seconds(0)) == std::future_status::ready;
  }

  // Queues task() (any callable returning T, also move-only). Throws
  // std::logic_error when full().
  template <class F>
  void submit(F&& task) {
    static_assert(std::is_invocable_r_v<T, std::decay_t<F>&>, "WorkQueue<T>::submit: task() must give a T");
    if (full()) throw std::logic_error("WorkQueue::submit: capacity tasks already in flight");
    Job job{std::make_unique<Callable<std::decay_t<F>>>(std::forward<F>(task)), {}};
    results_.push_back(job.result.get_future());
    try {
      std::lock_guard<std::mutex> lock(mutex_);
      jobs_.push_back(std::move(job));
    } catch (...) {
      results_.pop_back();
      throw;
    }
    cv_.notify_one();
  }

  // The result of the oldest task in flight, waiting for it; rethrows the
  // task's exception. Throws std::logic_error when empty().
  T next() {
    if (results_.empty()) throw std::logic_error("WorkQueue::next: no task in flight");
    std::future<T> result = std::move(results_.front());
    results_.pop_front();
    return result.get();
  }

  // Waits for every task in flight, discarding the results; once all are
  // done, rethrows the first exception (in submission order) among them.
  void finish() {
    std::exception_ptr first;
    while (!results_.empty()) {
      try {
        next();
      } catch (...) {
        if (!first) first = std::current_exception();
      }
    }
    if (first) std::rethrow_exception(first);
  }

 private:
  // A task, type-erased (std::function would need it copyable).
  struct Task {
    virtual ~Task() = default;
    virtual T run() = 0;
  };
  template <class F>
  struct Callable final : Task {
    template <class G>
    explicit Callable(G&& g) : f(std::forward<G>(g)) {}
    T run() override { return f(); }
    F f;
  };
  struct Job {
    std::unique_ptr<Task> task;
    std::promise<T> result;
  };

  void work() {
    for (;;) {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
      if (stop_) return;
      Job job = std::move(jobs_.front());
      jobs_.pop_front();
      lock.unlock();
      run(job);
    }
  }

  // Runs the task, destroys it (and what it captured), then publishes the
  // result: once next() has a result, nothing of its task is left.
  static void run(Job& job) {
    try {
      if constexpr (std::is_void_v<T>) {
        job.task->run();
        job.task.reset();
        job.result.set_value();
      } else {
        T value = job.task->run();
        job.task.reset();
        job.result.set_value(std::move(value));
      }
    } catch (...) {
      job.task.reset();
      job.result.set_exception(std::current_exception());
    }
  }

  // Drops the tasks not started (destroyed without running; their results
  // would be std::future_error), then joins every worker. noexcept: join
  // fails only for a thread that is not joinable or is the caller, and no
  // worker destroys its own queue.
  void stop() noexcept {
    std::deque<Job> dropped;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      dropped.swap(jobs_);
    }
    cv_.notify_all();
    dropped.clear();  // outside the lock: what the tasks captured may take locks of its own
    for (std::thread& t : workers_)
      if (t.joinable()) t.join();
  }

  const std::size_t capacity_;
  std::deque<std::future<T>> results_;  // the consumer's, oldest first
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;              // submitted, not started (under mutex_)
  bool stop_ = false;                 // under mutex_
  std::vector<std::thread> workers_;  // last: started once the rest exists
};

}  // namespace accumcl
