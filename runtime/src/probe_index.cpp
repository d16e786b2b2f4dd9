#include <overcast/runtime/probe_index.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace overcast::runtime {

NeighborList::NeighborList(std::size_t capacity) : capacity_(std::min<std::size_t>(capacity, kMaxCapacity)) {}

float NeighborList::bound2() const {
  return full() ? items_[size_ - 1].distance2 : std::numeric_limits<float>::infinity();
}

void NeighborList::offer(std::uint32_t probe, float distance2) {
  if (capacity_ == 0) return;
  auto less = [](const ProbeNeighbor& a, const ProbeNeighbor& b) {
    return a.distance2 != b.distance2 ? a.distance2 < b.distance2 : a.probe < b.probe;
  };
  const ProbeNeighbor cand{probe, distance2};
  if (full() && !less(cand, items_[size_ - 1])) return;
  std::size_t i = full() ? size_ - 1 : size_++;
  while (i > 0 && less(cand, items_[i - 1])) {
    items_[i] = items_[i - 1];
    --i;
  }
  items_[i] = cand;
}

namespace {
constexpr std::uint32_t kProbeMask = (1u << 30) - 1;

bool usable(const format::ProbePosition& p) {
  return (p.flags & format::kProbeValid) != 0 && std::isfinite(p.position[0]) && std::isfinite(p.position[1]) &&
         std::isfinite(p.position[2]);
}
}  // namespace

std::uint64_t ProbeIndex::bytes_for(std::size_t probe_count) { return probe_count * sizeof(Node); }

void ProbeIndex::clear() {
  nodes_.clear();
  nodes_.shrink_to_fit();
}

void ProbeIndex::build(std::span<const format::ProbePosition> probes, std::uint32_t first_probe) {
  std::size_t n = 0;
  for (const auto& p : probes) n += usable(p) ? 1 : 0;
  nodes_.clear();
  nodes_.reserve(n);  // exactly bytes_for(n) <= bytes_for(probes.size())
  for (std::size_t i = 0; i < probes.size(); ++i) {
    if (!usable(probes[i])) continue;
    Node node{};
    for (int a = 0; a < 3; ++a) node.pos[a] = probes[i].position[a];
    node.probe_axis = (first_probe + static_cast<std::uint32_t>(i)) & kProbeMask;
    nodes_.push_back(node);
  }
  build_range(0, nodes_.size(), 0);
}

// Median split on the axis of largest extent; the median node is stored at the middle of its
// range, its children are the two halves (an implicit tree: no pointers, 16 bytes per probe).
void ProbeIndex::build_range(std::size_t lo, std::size_t hi, int depth) {
  if (hi - lo <= 1) return;
  float mn[3], mx[3];
  for (int a = 0; a < 3; ++a) mn[a] = mx[a] = nodes_[lo].pos[a];
  for (std::size_t i = lo + 1; i < hi; ++i) {
    for (int a = 0; a < 3; ++a) {
      mn[a] = std::min(mn[a], nodes_[i].pos[a]);
      mx[a] = std::max(mx[a], nodes_[i].pos[a]);
    }
  }
  int axis = 0;
  for (int a = 1; a < 3; ++a) {
    if (mx[a] - mn[a] > mx[axis] - mn[axis]) axis = a;
  }
  const std::size_t mid = lo + (hi - lo) / 2;
  // Total order (coordinate, then probe index) so the tree does not depend on input order quirks.
  std::nth_element(nodes_.begin() + static_cast<std::ptrdiff_t>(lo), nodes_.begin() + static_cast<std::ptrdiff_t>(mid),
                   nodes_.begin() + static_cast<std::ptrdiff_t>(hi), [axis](const Node& a, const Node& b) {
                     if (a.pos[axis] != b.pos[axis]) return a.pos[axis] < b.pos[axis];
                     return (a.probe_axis & kProbeMask) < (b.probe_axis & kProbeMask);
                   });
  nodes_[mid].probe_axis = (nodes_[mid].probe_axis & kProbeMask) | (static_cast<std::uint32_t>(axis) << 30);
  build_range(lo, mid, depth + 1);
  build_range(mid + 1, hi, depth + 1);
}

void ProbeIndex::query(const glm::vec3& p, NeighborList& out) const {
  const float q[3] = {p.x, p.y, p.z};
  query_range(0, nodes_.size(), q, out);
}

void ProbeIndex::query_range(std::size_t lo, std::size_t hi, const float p[3], NeighborList& out) const {
  while (hi > lo) {
    const std::size_t mid = lo + (hi - lo) / 2;
    const Node& n = nodes_[mid];
    const float dx = n.pos[0] - p[0], dy = n.pos[1] - p[1], dz = n.pos[2] - p[2];
    const float d2 = dx * dx + dy * dy + dz * dz;
    if (d2 <= out.bound2()) out.offer(n.probe_axis & kProbeMask, d2);
    if (hi - lo == 1) return;
    const int axis = static_cast<int>(n.probe_axis >> 30);
    const float delta = p[axis] - n.pos[axis];
    // Near side first; the far side only if the splitting plane is closer than the current bound.
    std::size_t near_lo = lo, near_hi = mid, far_lo = mid + 1, far_hi = hi;
    if (delta > 0) {
      near_lo = mid + 1;
      near_hi = hi;
      far_lo = lo;
      far_hi = mid;
    }
    query_range(near_lo, near_hi, p, out);
    if (delta * delta > out.bound2()) return;
    lo = far_lo;
    hi = far_hi;
  }
}

void nearest_probes_linear(std::span<const format::ProbePosition> probes, std::uint32_t first_probe,
                           const glm::vec3& p, NeighborList& out) {
  for (std::size_t i = 0; i < probes.size(); ++i) {
    if (!usable(probes[i])) continue;
    const float dx = probes[i].position[0] - p.x, dy = probes[i].position[1] - p.y,
                dz = probes[i].position[2] - p.z;
    out.offer(first_probe + static_cast<std::uint32_t>(i), dx * dx + dy * dy + dz * dz);
  }
}

}  // namespace overcast::runtime
