#include <overcast/runtime/atlas.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

namespace overcast::runtime {

bool operator==(const Obb& a, const Obb& b) {
  return a.center == b.center && a.axis[0] == b.axis[0] && a.axis[1] == b.axis[1] && a.axis[2] == b.axis[2] &&
         a.half_extents == b.half_extents;
}

glm::vec3 obb_corner(const Obb& box, int k) {
  glm::vec3 p = box.center;
  for (int a = 0; a < 3; ++a) {
    const float s = (k >> a) & 1 ? 1.0f : -1.0f;
    p += s * box.half_extents[a] * box.axis[a];
  }
  return p;
}

glm::vec3 obb_local(const Obb& box, const glm::vec3& p) {
  glm::vec3 uvw;
  const glm::vec3 d = p - box.center;
  for (int a = 0; a < 3; ++a) {
    const float h = box.half_extents[a];
    // A flat box (h = 0) samples its middle along that axis.
    const float t = h > 0.0f ? 0.5f + 0.5f * glm::dot(d, box.axis[a]) / h : 0.5f;
    uvw[a] = std::clamp(std::isfinite(t) ? t : 0.5f, 0.0f, 1.0f);
  }
  return uvw;
}

GpuTexel pack_gpu_texel(const codec::Sh3Rgb& sh) {
  GpuTexel t{};
  std::size_t f = 0;  // coefficient i's channel ch at 3 i + ch; float 27 stays 0
  for (const glm::vec3& coefficient : sh.c)
    for (int ch = 0; ch < 3; ++ch) t[f++] = coefficient[ch];
  return t;
}

codec::Sh3Rgb unpack_gpu_texel(const GpuTexel& t) {
  codec::Sh3Rgb sh;
  std::size_t f = 0;
  for (glm::vec3& coefficient : sh.c)
    for (int ch = 0; ch < 3; ++ch) coefficient[ch] = t[f++];
  return sh;
}

namespace {
// Near-cubic arrangement of the capacity in blocks.
void atlas_dims(std::uint32_t cap, std::uint32_t& bx, std::uint32_t& by, std::uint32_t& bz) {
  bx = 1;
  while (bx * bx * bx < cap) ++bx;
  by = bx;
  while (bx * (by - 1) * bx >= cap && by > 1) --by;
  bz = (cap + bx * by - 1) / (bx * by);
}
}  // namespace

VolumeAtlas::VolumeAtlas(std::uint32_t capacity_blocks) : capacity_(std::max<std::uint32_t>(capacity_blocks, 1)) {
  atlas_dims(capacity_, bx_, by_, bz_);
  texels_.assign(static_cast<std::size_t>(width()) * height() * depth(), codec::Sh3Rgb{});
  objects_.reserve(capacity_);
  free_blocks_.reserve(capacity_);
  for (std::uint32_t b = capacity_; b-- > 0;) free_blocks_.push_back(b);  // block 0 handed out first
  stats_.capacity_blocks = capacity_;
}

std::uint64_t VolumeAtlas::bytes_for(std::uint32_t capacity_blocks) {
  const std::uint32_t cap = std::max<std::uint32_t>(capacity_blocks, 1);
  std::uint32_t bx = 0, by = 0, bz = 0;
  atlas_dims(cap, bx, by, bz);
  const std::uint64_t texels = 8ull * bx * by * bz;
  return texels * sizeof(codec::Sh3Rgb) + cap * (sizeof(Object) + 2 * sizeof(std::uint32_t));
}

std::size_t VolumeAtlas::texel_index(std::uint32_t block, int k) const {
  const std::uint32_t ox = 2 * (block % bx_), oy = 2 * ((block / bx_) % by_), oz = 2 * (block / (bx_ * by_));
  const std::uint32_t x = ox + (k & 1), y = oy + ((k >> 1) & 1), z = oz + ((k >> 2) & 1);
  return x + static_cast<std::size_t>(width()) * (y + static_cast<std::size_t>(height()) * z);
}

std::array<std::uint32_t, 3> VolumeAtlas::block_origin(std::uint32_t block) const {
  return {2 * (block % bx_), 2 * ((block / bx_) % by_), 2 * (block / (bx_ * by_))};
}

void VolumeAtlas::take_changed_blocks(std::vector<std::uint32_t>& out) {
  out.clear();
  for (Object& o : objects_) {
    if (o.live && o.changed) out.push_back(o.block);
    o.changed = false;
  }
  std::sort(out.begin(), out.end());
}

std::array<GpuTexel, 8> VolumeAtlas::gpu_block(std::uint32_t block) const {
  std::array<GpuTexel, 8> out{};
  if (block >= capacity_) return out;
  for (int k = 0; k < 8; ++k) out[static_cast<std::size_t>(k)] = pack_gpu_texel(texels_[texel_index(block, k)]);
  return out;
}

VolumeAtlas::Object* VolumeAtlas::find(ObjectId id) {
  if (id == 0 || id > objects_.size() || !objects_[id - 1].live) return nullptr;
  return &objects_[id - 1];
}
const VolumeAtlas::Object* VolumeAtlas::find(ObjectId id) const {
  if (id == 0 || id > objects_.size() || !objects_[id - 1].live) return nullptr;
  return &objects_[id - 1];
}

Result<ObjectId> VolumeAtlas::add_object(const Obb& box) {
  if (free_blocks_.empty()) {
    return Error{Errc::kAtlasFull, "volume atlas: all " + std::to_string(capacity_) + " blocks are in use"};
  }
  const std::uint32_t block = free_blocks_.back();
  free_blocks_.pop_back();
  std::uint32_t slot = 0;
  if (!free_ids_.empty()) {
    slot = free_ids_.back();
    free_ids_.pop_back();
  } else {
    slot = static_cast<std::uint32_t>(objects_.size());
    objects_.emplace_back();
  }
  objects_[slot] = Object{box, block, true, true, false};
  ++stats_.allocations;
  ++stats_.blocks_in_use;
  return ObjectId{slot + 1};
}

Result<void> VolumeAtlas::set_box(ObjectId id, const Obb& box) {
  Object* o = find(id);
  if (!o) return Error{Errc::kInvalidArgument, "volume atlas: unknown object " + std::to_string(id)};
  if (!(o->box == box)) {
    o->box = box;
    o->dirty = true;
  }
  return {};
}

Result<void> VolumeAtlas::remove_object(ObjectId id) {
  Object* o = find(id);
  if (!o) return Error{Errc::kInvalidArgument, "volume atlas: unknown object " + std::to_string(id)};
  free_blocks_.push_back(o->block);
  free_ids_.push_back(id - 1);
  o->live = false;
  ++stats_.frees;
  --stats_.blocks_in_use;
  return {};
}

void VolumeAtlas::mark_all_dirty() {
  for (Object& o : objects_)
    if (o.live) o.dirty = true;
}

bool VolumeAtlas::contains(ObjectId id) const { return find(id) != nullptr; }
bool VolumeAtlas::dirty(ObjectId id) const {
  const Object* o = find(id);
  return o && o->dirty;
}
std::int64_t VolumeAtlas::block_of(ObjectId id) const {
  const Object* o = find(id);
  return o ? std::int64_t{o->block} : -1;
}
const Obb* VolumeAtlas::box(ObjectId id) const {
  const Object* o = find(id);
  return o ? &o->box : nullptr;
}

std::size_t VolumeAtlas::update(const CornerEvaluator& evaluate) {
  std::size_t evaluated = 0;
  for (Object& o : objects_) {
    if (!o.live) continue;
    if (!o.dirty) {
      ++stats_.skipped_clean;
      continue;
    }
    bool complete = true;
    for (int k = 0; k < 8; ++k) {
      const glm::vec3 corner = obb_corner(o.box, k);
      glm::vec3 outward = corner - o.box.center;
      const float len = glm::length(outward);
      outward = len > 0.0f ? outward / len : glm::vec3(0.0f);
      codec::Sh3Rgb sh{};
      if (!evaluate(corner, outward, o.box, sh)) complete = false;
      texels_[texel_index(o.block, k)] = sh;
    }
    o.dirty = !complete;
    o.changed = true;
    ++evaluated;
    ++stats_.evaluations;
  }
  return evaluated;
}

codec::Sh3Rgb VolumeAtlas::trilinear(std::span<const codec::Sh3Rgb, 8> corners, const glm::vec3& uvw) {
  codec::Sh3Rgb out{};
  for (int k = 0; k < 8; ++k) {
    const float w = ((k & 1) ? uvw.x : 1.0f - uvw.x) * ((k & 2) ? uvw.y : 1.0f - uvw.y) *
                    ((k & 4) ? uvw.z : 1.0f - uvw.z);
    for (int i = 0; i < codec::kSh3Count; ++i) out.c[i] += w * corners[k].c[i];
  }
  return out;
}

Result<codec::Sh3Rgb> VolumeAtlas::sample(ObjectId id, const glm::vec3& p) const {
  const Object* o = find(id);
  if (!o) return Error{Errc::kInvalidArgument, "volume atlas: unknown object " + std::to_string(id)};
  codec::Sh3Rgb corners[8];
  for (int k = 0; k < 8; ++k) corners[k] = texels_[texel_index(o->block, k)];
  return trilinear(std::span<const codec::Sh3Rgb, 8>(corners), obb_local(o->box, p));
}

AtlasStats VolumeAtlas::stats() const { return stats_; }

}  // namespace overcast::runtime
