// A consumer thread fed in batches: the producer appends items to a batch and hands full batches over; the
// worker consumes them in submission order. A replay uses it to format and write its output files while
// the main thread parses, decodes and navigates: the two halves cost about the same, and a replay is a
// batch job on a machine with more than one core.
//
// Bounded: at most two batches exist (the one being filled and the one being consumed), so a slow disk
// stalls the producer instead of growing memory. An exception thrown by the consumer stops the worker;
// push() and finish() then rethrow it on the producer's thread.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace navgw::gw {

template <class Item>
class BatchWorker {
 public:
  using Consumer = std::function<void(const Item&)>;

  BatchWorker(Consumer consume, std::size_t batch_size)
      : consume_(std::move(consume)), batch_size_(batch_size > 0 ? batch_size : 1) {
    filling_.reserve(batch_size_);
    thread_ = std::thread([this] { run(); });
  }
  BatchWorker(const BatchWorker&) = delete;
  BatchWorker& operator=(const BatchWorker&) = delete;
  // Without finish() (an exception unwinding the producer): stops after the batch in hand, drops the rest.
  ~BatchWorker() {
    if (!thread_.joinable()) return;
    {
      const std::lock_guard lock(mutex_);
      stop_ = true;
      handed_.clear();
    }
    changed_.notify_all();
    thread_.join();
  }

  void push(Item item) {
    filling_.push_back(std::move(item));
    if (filling_.size() >= batch_size_) hand_over();
  }

  // Consumes everything pushed, joins the worker and rethrows the consumer's exception, if any.
  void finish() {
    if (!thread_.joinable()) return;
    hand_over();
    {
      const std::lock_guard lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
    if (error_) std::rethrow_exception(error_);
  }

 private:
  // Waits until the worker has taken the previous batch, then hands this one over.
  void hand_over() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [this] { return handed_.empty() || error_; });
    if (error_) {
      lock.unlock();
      finish_after_error();
    }
    std::swap(handed_, filling_);
    lock.unlock();
    changed_.notify_all();
    filling_.clear();
  }

  [[noreturn]] void finish_after_error() {
    thread_.join();
    std::rethrow_exception(error_);
  }

  void run() {
    std::vector<Item> batch;
    batch.reserve(batch_size_);
    for (;;) {
      {
        std::unique_lock lock(mutex_);
        changed_.wait(lock, [this] { return !handed_.empty() || stop_; });
        if (handed_.empty()) return;  // stopped with nothing left
        std::swap(batch, handed_);
      }
      changed_.notify_all();
      try {
        for (const Item& item : batch)
          consume_(item);
      } catch (...) {
        const std::lock_guard lock(mutex_);
        error_ = std::current_exception();
        changed_.notify_all();
        return;
      }
      batch.clear();
    }
  }

  Consumer consume_;
  std::size_t batch_size_;
  std::vector<Item> filling_;  // producer side only
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Item> handed_;  // guarded by mutex_
  bool stop_ = false;         // guarded by mutex_
  std::exception_ptr error_;  // guarded by mutex_; set once, by the worker
  std::thread thread_;
};

}  // namespace navgw::gw
