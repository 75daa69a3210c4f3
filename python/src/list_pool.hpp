#pragma once
/// \file
/// Neighbour lists that come back from NumPy: the arrays find() returns own a heap list, and
/// when NumPy frees the last of them the list returns to its search object's pool, so that the
/// next find() writes into memory that is allocated and touched already. (A fresh list of the
/// 200,000-point block is zero-filled by its resize and faulted in page by page: about 2 ms of a
/// 22 ms find.) No Python in here.

#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "sphns/search/neighbour_list.hpp"

namespace sphns::python {

class ListPool {
 public:
  /// Lists kept at most: a caller's loop holds the previous step's arrays while the next find()
  /// runs, so two suffice for the steady state.
  static constexpr std::size_t capacity = 2;

  /// A returned list (its buffers keep their capacity and size), or a new one.
  [[nodiscard]] std::unique_ptr<NeighbourList> take() {
    const std::lock_guard lock(mutex_);
    if (lists_.empty())
      return std::make_unique<NeighbourList>();
    auto list = std::move(lists_.back());
    lists_.pop_back();
    return list;
  }
  /// Keeps `list` for a later take(), or frees it when the pool is full.
  void give(std::unique_ptr<NeighbourList> list) {
    const std::lock_guard lock(mutex_);
    if (lists_.size() < capacity)
      lists_.push_back(std::move(list));
  }
  /// Bytes held by the pooled lists.
  [[nodiscard]] std::size_t bytes() const {
    const std::lock_guard lock(mutex_);
    std::size_t b = 0;
    for (const auto& l : lists_)
      b += l->bytes();
    return b;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<NeighbourList>> lists_;
};

}  // namespace sphns::python
