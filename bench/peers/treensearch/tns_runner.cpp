#include "tns_runner.hpp"

#include "TreeNSearch.h"

struct TnsRunner::Impl {
  tns::TreeNSearch search;
  int fluid = -1, boundary = -1;
  int n_fluid = 0, n_boundary = 0;
};

TnsRunner::TnsRunner(const float* fluid_xyz, int n_fluid, const float* boundary_xyz, int n_boundary,
                     float radius, int threads)
    : impl_(std::make_unique<Impl>()) {
  auto& s = impl_->search;
  impl_->n_fluid = n_fluid;
  impl_->n_boundary = n_boundary;
  s.set_n_threads(threads);
  s.set_search_radius(radius);
  impl_->fluid = s.add_point_set(fluid_xyz, n_fluid);
  if (boundary_xyz != nullptr && n_boundary > 0)
    impl_->boundary = s.add_point_set(boundary_xyz, n_boundary);
  s.set_all_searches(false);
  s.set_active_search(impl_->fluid, impl_->fluid, true);
  if (impl_->boundary >= 0)
    s.set_active_search(impl_->fluid, impl_->boundary, true);  // boundary does not search
}

TnsRunner::~TnsRunner() = default;

void TnsRunner::run() {
  impl_->search.run();
}

void TnsRunner::to_csr(std::vector<std::size_t>& offsets,
                       std::vector<std::uint32_t>& indices) const {
  const auto& s = impl_->search;
  offsets.assign(1, 0);
  indices.clear();
  for (int i = 0; i < impl_->n_fluid; ++i) {
    const auto a = s.get_neighborlist(impl_->fluid, impl_->fluid, i);
    for (int k = 0; k < a.size(); ++k)
      indices.push_back(static_cast<std::uint32_t>(a[k]));
    if (impl_->boundary >= 0) {
      const auto b = s.get_neighborlist(impl_->fluid, impl_->boundary, i);
      for (int k = 0; k < b.size(); ++k)
        indices.push_back(static_cast<std::uint32_t>(impl_->n_fluid + b[k]));
    }
    offsets.push_back(indices.size());
  }
}

std::size_t TnsRunner::pair_count() const {
  const auto& s = impl_->search;
  std::size_t n = 0;
  for (int i = 0; i < impl_->n_fluid; ++i) {
    n += static_cast<std::size_t>(s.get_neighborlist(impl_->fluid, impl_->fluid, i).size());
    if (impl_->boundary >= 0)
      n += static_cast<std::size_t>(s.get_neighborlist(impl_->fluid, impl_->boundary, i).size());
  }
  return n;
}

std::uint64_t TnsRunner::neighbourlist_bytes() const {
  return impl_->search.get_neighborlist_n_bytes();
}
