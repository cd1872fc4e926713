#include "mobman/model/interrupt.h"

#include <atomic>
#include <chrono>
#include <mutex>

namespace mobman {

namespace {

std::mutex g_mutex;
std::function<void()> g_check;  // guarded by g_mutex
std::atomic<bool> g_installed{false};
std::atomic<bool> g_requested{false};

}  // namespace

void SetInterruptCheck(std::function<void()> check) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_check = std::move(check);
  g_installed = static_cast<bool>(g_check);
}

void ClearInterrupt() { g_requested = false; }

bool InterruptRequested() { return g_requested; }

void CheckInterrupt() {
  if (g_requested) throw Interrupted();
  if (!g_installed) return;
  using Clock = std::chrono::steady_clock;
  thread_local Clock::time_point last{};
  const Clock::time_point now = Clock::now();
  if (now - last < std::chrono::milliseconds(100)) return;
  last = now;
  std::function<void()> check;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    check = g_check;
  }
  if (!check) return;
  try {
    check();
  } catch (...) {
    g_requested = true;
    throw;
  }
}

}  // namespace mobman
