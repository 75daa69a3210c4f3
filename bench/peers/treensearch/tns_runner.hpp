#pragma once
// A thin adapter around tns::TreeNSearch, compiled in its own translation unit with
// TreeNSearch's own flags (-march=native -mavx: its header carries AVX2 types and
// intrinsics), so that the driver itself is compiled like any sphns consumer.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

class TnsRunner {
 public:
  // fluid_xyz: n_fluid interleaved xyz points (the queries); boundary_xyz: n_boundary points
  // that are found but do not search (nullptr / 0: one set). The arrays must outlive the
  // runner. threads: TreeNSearch::set_n_threads.
  TnsRunner(const float* fluid_xyz, int n_fluid, const float* boundary_xyz, int n_boundary,
            float radius, int threads);
  ~TnsRunner();
  // One per-step search: TreeNSearch::run() (AABB, cells, octree, leaves, lists).
  void run();
  // The lists of the fluid points in CSR form, boundary indices shifted by n_fluid.
  void to_csr(std::vector<std::size_t>& offsets, std::vector<std::uint32_t>& indices) const;
  [[nodiscard]] std::size_t pair_count() const;
  [[nodiscard]] std::uint64_t neighbourlist_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
