// Nearest-probe queries: a static kd-tree over the valid probes of one streaming cell, built once
// when the cell becomes resident (not a linear scan per query).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include <overcast/format/lighting.hpp>

namespace overcast::runtime {

/// Probes blended per sample: the 10 closest (spec/lighting.md 11).
inline constexpr std::size_t kProbeNeighbors = 10;
/// Queries keep one more neighbour than they use: its distance is the radius at which the distance
/// weight reaches zero, so a probe entering or leaving the set does so with weight 0.
inline constexpr std::size_t kProbeQueryCount = kProbeNeighbors + 1;

struct ProbeNeighbor {
  std::uint32_t probe = 0;  ///< global probe index (order of the kProbeLayout section)
  float distance2 = 0.0f;   ///< squared distance, m^2
};

/// The widened query of a point lookup whose nearest probes are all hidden (lighting.hpp,
/// point_probe_weights): the visible ones are looked for among this many nearest.
inline constexpr std::size_t kProbeWideQuery = 32;

/// Sorted-by-(distance2, probe) list of at most `capacity` neighbours (at most kMaxCapacity);
/// merging queries over several cells into one list gives the same result as one query over
/// their union.
class NeighborList {
 public:
  static constexpr std::size_t kMaxCapacity = kProbeWideQuery;
  explicit NeighborList(std::size_t capacity = kProbeQueryCount);
  void clear() { size_ = 0; }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  bool full() const { return size_ == capacity_; }
  /// Squared distance a candidate must beat to enter (infinity while not full).
  float bound2() const;
  void offer(std::uint32_t probe, float distance2);
  std::span<const ProbeNeighbor> items() const { return {items_, size_}; }

 private:
  ProbeNeighbor items_[kMaxCapacity];
  std::size_t size_ = 0;
  std::size_t capacity_;
};

/// Immutable kd-tree over a contiguous probe range [first_probe, first_probe + probes.size()).
/// Invalid probes (no kProbeValid flag) and non-finite positions are left out.
class ProbeIndex {
 public:
  ProbeIndex() = default;
  /// Upper bound of the heap bytes build() uses for n probes (the streaming budget reserves it).
  static std::uint64_t bytes_for(std::size_t probe_count);
  /// Deterministic: the same probes give the same tree. Precondition: first_probe + probes.size()
  /// <= 2^30 (probe indices share a word with the split axis).
  void build(std::span<const format::ProbePosition> probes, std::uint32_t first_probe);
  void clear();
  std::size_t size() const { return nodes_.size(); }
  std::uint64_t heap_bytes() const { return nodes_.capacity() * sizeof(Node); }
  /// Offers every indexed probe closer than out.bound2() to `out` (branch-and-bound).
  void query(const glm::vec3& p, NeighborList& out) const;

  /// The implicit tree, for uploads to a GPU that runs the same query: the node of range
  /// [lo, hi) is nodes()[lo + (hi - lo) / 2], its children the ranges [lo, mid) and [mid + 1, hi),
  /// split on axis probe_axis >> 30 (the node's own coordinate); the whole tree is [0, size()).
  struct Node {
    float pos[3];
    std::uint32_t probe_axis;  ///< probe index (low 30 bits), split axis (high 2 bits)
  };
  std::span<const Node> nodes() const { return nodes_; }

 private:
  void build_range(std::size_t lo, std::size_t hi, int depth);
  void query_range(std::size_t lo, std::size_t hi, const float p[3], NeighborList& out) const;
  std::vector<Node> nodes_;
};

/// Brute force over a probe span (tests and benchmarks' baseline): same result as the index.
void nearest_probes_linear(std::span<const format::ProbePosition> probes, std::uint32_t first_probe,
                           const glm::vec3& p, NeighborList& out);

}  // namespace overcast::runtime
