// WorkQueue (host/include/accumcl/work_queue.hpp), the worker queue behind
// resample's decoding and the command's writer: results in submission order,
// the bound on tasks in flight, a task's exception handed to the consumer,
// destruction with tasks pending, and a thread that fails to start.
#include "accumcl/work_queue.hpp"

#include <gtest/gtest.h>

#include <pthread.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <future>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

namespace accumcl {
namespace {

using namespace std::chrono_literals;

// Waits (at most 10 s, so that a failing test does not hang) until pred().
template <class P>
bool eventually(P pred) {
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

// The tasks running at once, and the most seen.
struct Concurrency {
  std::atomic<int> now{0}, most{0};
  void enter() {
    const int n = ++now;
    int m = most.load();
    while (n > m && !most.compare_exchange_weak(m, n)) {
    }
  }
  void leave() { --now; }
};

// A token that counts the live (not moved-from) copies of itself.
struct Token {
  static std::atomic<int> live;
  bool owns = true;
  Token() { ++live; }
  Token(const Token&) { ++live; }
  Token(Token&& o) noexcept : owns(o.owns) { o.owns = false; }
  Token& operator=(const Token&) = delete;
  ~Token() {
    if (owns) --live;
  }
};
std::atomic<int> Token::live{0};

struct Oops : std::runtime_error {
  using std::runtime_error::runtime_error;
};

TEST(WorkQueue, ResultsComeBackInSubmissionOrder) {
  constexpr int kTasks = 300;
  std::mt19937 rng(3);
  std::vector<int> delay_us(kTasks);
  for (int& d : delay_us) d = static_cast<int>(rng() % 400);
  WorkQueue<int> q(4, 8);
  int submitted = 0;
  for (int want = 0; want < kTasks; ++want) {
    while (submitted < kTasks && !q.full()) {
      const int i = submitted++;
      q.submit([i, d = delay_us[i]] {
        std::this_thread::sleep_for(std::chrono::microseconds(d));
        return i;
      });
    }
    ASSERT_EQ(q.next(), want);
  }
  EXPECT_TRUE(q.empty());
}

TEST(WorkQueue, MoveOnlyTasksAndResults) {
  WorkQueue<std::unique_ptr<int>> q(2, 2);
  auto p = std::make_unique<int>(7);
  q.submit([p = std::move(p)]() mutable { return std::move(p); });
  q.submit([] { return std::make_unique<int>(8); });
  EXPECT_EQ(*q.next(), 7);
  EXPECT_EQ(*q.next(), 8);
}

TEST(WorkQueue, AtMostCapacityTasksInFlight) {
  // More threads than capacity: the capacity is what bounds.
  std::promise<void> open;
  const std::shared_future<void> gate = open.get_future().share();
  Concurrency c;
  WorkQueue<int> q(6, 3);
  EXPECT_EQ(q.capacity(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(q.full());
    q.submit([&c, gate, i] {
      c.enter();
      gate.wait_for(10s);
      c.leave();
      return i;
    });
    EXPECT_EQ(q.in_flight(), static_cast<std::size_t>(i + 1));
  }
  EXPECT_TRUE(q.full());
  EXPECT_THROW(q.submit([] { return -1; }), std::logic_error);
  EXPECT_EQ(q.in_flight(), 3u);
  EXPECT_TRUE(eventually([&] { return c.now == 3; }));
  EXPECT_FALSE(q.ready());  // all three running: next() would wait
  open.set_value();
  EXPECT_TRUE(eventually([&] { return q.ready(); }));
  EXPECT_EQ(q.next(), 0);
  EXPECT_FALSE(q.full());  // a slot is free again
  q.submit([] { return 3; });
  for (int i = 1; i <= 3; ++i) EXPECT_EQ(q.next(), i);
  EXPECT_FALSE(q.ready());  // nothing in flight
  EXPECT_THROW(q.next(), std::logic_error);
  EXPECT_EQ(c.most, 3);
}

TEST(WorkQueue, TasksAndWhatTheyCaptureNeverExceedTheBound) {
  // What a task captured is gone by the time next() hands out its result, so
  // the consumer never sees more than `capacity` captures alive, even right
  // after it has taken a result and submitted the next task.
  constexpr std::size_t kCapacity = 3;
  Concurrency running;
  std::atomic<int> most_live{0};
  {
    WorkQueue<int> q(8, kCapacity);
    int submitted = 0;
    for (int want = 0; want < 200; ++want) {
      while (submitted < 200 && !q.full()) {
        const int i = submitted++;
        q.submit([&running, i, t = Token()] {
          running.enter();
          std::this_thread::sleep_for(std::chrono::microseconds(50 * (i % 5)));
          running.leave();
          return i;
        });
        most_live = std::max(most_live.load(), Token::live.load());
      }
      ASSERT_EQ(q.next(), want);
    }
  }
  EXPECT_LE(most_live, static_cast<int>(kCapacity));
  EXPECT_LE(running.most, static_cast<int>(kCapacity));
  EXPECT_EQ(Token::live, 0);
}

TEST(WorkQueue, ExceptionsGoToTheConsumer) {
  WorkQueue<int> q(2, 4);
  q.submit([] { return 1; });
  q.submit([]() -> int { throw Oops("frame 2 is broken"); });
  q.submit([] { return 3; });
  EXPECT_EQ(q.next(), 1);
  try {
    q.next();
    ADD_FAILURE() << "no exception";
  } catch (const Oops& e) {  // its own type, not a wrapper
    EXPECT_STREQ(e.what(), "frame 2 is broken");
  }
  EXPECT_EQ(q.next(), 3);  // the queue goes on

  // finish(): every task completes, then the first failure is rethrown.
  WorkQueue<void> w(1, 4);
  std::atomic<int> ran{0};
  w.submit([&] {
    ++ran;
    throw Oops("first");
  });
  w.submit([&] {
    ++ran;
    throw Oops("second");
  });
  w.submit([&] { ++ran; });
  try {
    w.finish();
    ADD_FAILURE() << "no exception";
  } catch (const Oops& e) {
    EXPECT_STREQ(e.what(), "first");
  }
  EXPECT_EQ(ran, 3);
  EXPECT_TRUE(w.empty());
}

TEST(WorkQueue, DestructionDropsPendingTasksAndJoinsTheRunningOne) {
  // One worker, stuck in task 0; tasks 1..7 wait behind it. The destructor
  // destroys 1..7 without running them (the last one's capture, when
  // destroyed, lets task 0 finish), then joins the worker.
  std::promise<void> release;
  const std::shared_future<void> released = release.get_future().share();
  std::atomic<bool> first_started{false}, first_done{false}, released_by_drop{false};
  std::atomic<int> later_ran{0};
  {
    WorkQueue<void> q(1, 8);
    q.submit([&, released] {
      first_started = true;
      released_by_drop = released.wait_for(10s) == std::future_status::ready;
      first_done = true;
    });
    for (int i = 0; i < 6; ++i) q.submit([&] { ++later_ran; });
    std::shared_ptr<int> on_drop(new int(0), [&](int* p) {
      delete p;
      release.set_value();
    });
    q.submit([&, d = std::move(on_drop)] { ++later_ran; });
    ASSERT_TRUE(eventually([&] { return first_started.load(); }));
  }
  EXPECT_TRUE(first_done);
  EXPECT_TRUE(released_by_drop);
  EXPECT_EQ(later_ran, 0);
}

TEST(WorkQueue, DestructionWithResultsNotTaken) {
  Token::live = 0;
  {
    WorkQueue<Token> q(2, 4);
    for (int i = 0; i < 4; ++i) q.submit([] { return Token(); });
    ASSERT_TRUE(eventually([] { return Token::live == 4; }));  // all done, none taken
  }
  EXPECT_EQ(Token::live, 0);
}

TEST(WorkQueue, BadSizesAreRefused) {
  EXPECT_THROW(WorkQueue<int>(0, 1), std::invalid_argument);
  EXPECT_THROW(WorkQueue<int>(1, 0), std::invalid_argument);
}

// --- a thread that cannot be started ----------------------------------------------

std::size_t address_space_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0;
  statm >> pages;
  return pages * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

int threads_of_this_process() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("Threads:", 0) == 0) return std::stoi(line.substr(8));
  return -1;
}

// In a child process: 1 MiB thread stacks and an address-space limit with
// room for a few of them, so that starting 64 workers fails part-way. Exit
// status 0: the constructor threw std::system_error and no thread is left;
// 3: the limit did not stop thread creation (skipped); else a failure.
int start_too_many_threads() {
  pthread_attr_t attr;
  if (pthread_attr_init(&attr) != 0 || pthread_attr_setstacksize(&attr, 1 << 20) != 0 ||
      pthread_setattr_default_np(&attr) != 0)
    return 3;
  const rlim_t limit = address_space_bytes() + (4u << 20);
  const rlimit r{limit, limit};
  if (setrlimit(RLIMIT_AS, &r) != 0) return 3;
  try {
    WorkQueue<int> one(1, 1);  // at least one worker can start under the limit
  } catch (...) {
    return 6;
  }
  try {
    WorkQueue<int> q(64, 4);
    return 3;
  } catch (const std::system_error&) {
  } catch (...) {
    return 4;
  }
  // A joined thread may be counted for a moment after join returns.
  for (int i = 0; i < 1000 && threads_of_this_process() != 1; ++i) std::this_thread::sleep_for(1ms);
  return threads_of_this_process() == 1 ? 0 : 5;
}

TEST(WorkQueue, ThreadCreationFailingPartWayJoinsTheStartedOnes) {
  const pid_t pid = fork();
  ASSERT_NE(pid, -1);
  if (pid == 0) _exit(start_too_many_threads());
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  // std::terminate (a joinable std::thread destroyed) would end it by SIGABRT.
  ASSERT_TRUE(WIFEXITED(status)) << "the child was killed by signal " << WTERMSIG(status);
  if (WEXITSTATUS(status) == 3) GTEST_SKIP() << "could not make thread creation fail here";
  EXPECT_EQ(WEXITSTATUS(status), 0) << "4: another exception than std::system_error, "
                                       "5: threads left running, 6: not even one thread started";
}

}  // namespace
}  // namespace accumcl
