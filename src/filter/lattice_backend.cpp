// Lattice backend: Eq. 1 with the permutohedral lattice of Adams, Baek and Davis (2010) over the
// 6-D points p = (c / σs, n^k / σr), as the paper evaluates it. Each iteration splats the signal
// (A n, A) / Ā of every face onto the 7 vertices of its enclosing simplex with barycentric weights,
// blurs with [1 2 1] along the 7 lattice directions (only through vertices that received a splat),
// and slices at the same barycentric weights; the result is normalised per face (dividing by the
// homogeneous coordinate K_i first would not change its direction). The method is kept as
// published, its approximations included: the effective kernel is wider than σ, a face's total
// weight depends on where it falls in its simplex. One published defect is fixed: keys are int32
// (the reference code's int16 keys wrap silently far from the origin and alias distant vertices).
//
// Speed (the point of the method) comes from:
// - partitions of the lattice by remainder (a lattice point's coordinates are all ≡ r mod d+1):
//   each of P tasks owns an equal share of the remainders (one shared remainder is split by key
//   hash), finds the simplices of all faces (SIMD; keys, hashes and weights only for its own
//   remainders) and inserts only its own vertices into its own hash table: no locks, each vertex's
//   splat sum accumulated by one task in face order, results the same for any thread count;
// - open addressing with 8-byte slots (hash tag, vertex id) over dense int32 keys, slots of the
//   next block of faces prefetched;
// - faces in Morton order, so consecutive faces share vertices (runs of them accumulate in a
//   register without a lookup; splat and slice stay in cache) and vertex ids, numbered in
//   first-touch order, are spatially coherent (the blur's gathers too);
// - neighbour ids along all d+1 directions looked up once per iteration, batched and prefetched,
//   one lookup per neighbour pair (the vertex found records the reverse link); then pure gather
//   blurs on float4 values (signal and homogeneous coordinate);
// - every buffer kept across iterations (no page faults after the first).

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include "detail/memory.h"
#include "filter/backends.h"
#include "filter/permutohedral.h"
#include "filter/point_set.h"
#include "rgnf/errors.h"

namespace rgnf::detail {
namespace {

constexpr int kD = kLatticeDim;
constexpr int kR = kLatticeVertices;
constexpr int kMaxPartitionBits = 4;  // at most 16 partitions; ids carry the partition in 4 bits
constexpr std::int32_t kPartitionMask = (1 << kMaxPartitionBits) - 1;
constexpr std::int32_t kMaxLocalVertices = (std::int32_t{1} << (31 - kMaxPartitionBits)) - 1024;

struct alignas(16) Float4 {
  float v[4];
};

struct Slot {
  std::uint32_t tag;  // the key's hash
  std::int32_t id;    // local vertex id, -1 when empty
};

// One partition of the lattice: its vertices (keys, values, blur neighbours) and their table.
struct Partition {
  std::vector<Slot> slots;
  std::uint32_t mask = 0;
  std::int32_t size = 0;
  std::vector<std::int32_t> keys;  // kD per vertex
  std::vector<Float4> value, blurred;
  std::vector<std::int32_t> next, prev;  // kR per vertex: encoded neighbours along each direction, -1 if none

  void reset(std::int32_t expected) {
    size = 0;
    keys.clear();
    value.clear();
    std::uint32_t cap = 64;
    while (cap < static_cast<std::uint32_t>(expected) * 2u && cap < (1u << 30)) cap <<= 1;
    if (slots.size() != cap) {
      std::vector<Slot>().swap(slots);
      resize_huge(slots, cap);
    }
    mask = cap - 1;
    std::memset(static_cast<void*>(slots.data()), 0xFF, slots.size() * sizeof(Slot));
  }

  void grow() {
    std::vector<Slot> old;
    old.swap(slots);
    resize_huge(slots, old.size() * 2);
    std::memset(static_cast<void*>(slots.data()), 0xFF, slots.size() * sizeof(Slot));
    mask = static_cast<std::uint32_t>(slots.size() - 1);
    for (const Slot& s : old) {
      if (s.id < 0) continue;
      std::uint32_t i = s.tag & mask;
      while (slots[i].id >= 0) i = (i + 1) & mask;
      slots[i] = s;
    }
  }

  const std::int32_t* key(std::int32_t id) const { return keys.data() + static_cast<size_t>(id) * kD; }

  // Element by element (the query may sit in strided storage, or was just stored int by int:
  // wider loads of it would stall on store forwarding).
  template <int kStride>
  bool same_key(std::int32_t id, const std::int32_t* k) const {
    const std::int32_t* a = key(id);
    return a[0] == k[0] && a[1] == k[kStride] && a[2] == k[2 * kStride] && a[3] == k[3 * kStride] &&
           a[4] == k[4 * kStride] && a[5] == k[5 * kStride];
  }

  std::int32_t find(std::uint32_t h, const std::int32_t* k) const {
    for (std::uint32_t i = h & mask;; i = (i + 1) & mask) {
      const Slot s = slots[i];
      if (s.id < 0) return -1;
      if (s.tag == h && same_key<1>(s.id, k)) return s.id;
    }
  }

  // The key is k[0], k[kStride], ..., k[(d-1) kStride].
  template <int kStride>
  std::int32_t find_or_insert(std::uint32_t h, const std::int32_t* k) {
    std::uint32_t i = h & mask;
    for (;; i = (i + 1) & mask) {
      const Slot s = slots[i];
      if (s.id < 0) break;
      if (s.tag == h && same_key<kStride>(s.id, k)) return s.id;
    }
    const std::int32_t id = size++;
    slots[i] = {h, id};
    for (int c = 0; c < kD; ++c) keys.push_back(k[c * kStride]);
    value.push_back(Float4{{0.0f, 0.0f, 0.0f, 0.0f}});
    // Linear probing stays short below a load of 1/2.
    if (static_cast<std::uint32_t>(size) * 2u > mask) grow();
    return id;
  }
};

// Faces in Morton (Z) order of cells of kMortonCell σ: faces close in space are close in the order at
// every scale, so the lattice vertices a run of faces touches stay few and recently used (rows of
// a grid would revisit each vertex only a whole row later, after it left the cache).
constexpr double kMortonCell = 0.25;

std::vector<std::int32_t> morton_order(const RowMatrixX3d& P) {
  const Index n = P.rows();
  const Eigen::RowVector3d lo = P.colwise().minCoeff(), hi = P.colwise().maxCoeff();
  const double cell = std::max(kMortonCell, (hi - lo).maxCoeff() * 0x1.0p-20);
  auto spread = [](std::uint64_t x) {  // 21 bits to every third of 63
    x &= 0x1FFFFF;
    x = (x | x << 32) & 0x1F00000000FFFFULL;
    x = (x | x << 16) & 0x1F0000FF0000FFULL;
    x = (x | x << 8) & 0x100F00F00F00F00FULL;
    x = (x | x << 4) & 0x10C30C30C30C30C3ULL;
    x = (x | x << 2) & 0x1249249249249249ULL;
    return x;
  };
  std::vector<std::pair<std::uint64_t, std::int32_t>> keyed(static_cast<size_t>(n));
  tbb::parallel_for(tbb::blocked_range<Index>(0, n, 16384), [&](const tbb::blocked_range<Index>& r) {
    for (Index i = r.begin(); i < r.end(); ++i) {
      std::uint64_t code = 0;
      for (int c = 0; c < 3; ++c) code |= spread(static_cast<std::uint64_t>((P(i, c) - lo(c)) / cell)) << c;
      keyed[i] = {code, static_cast<std::int32_t>(i)};
    }
  });
  // Keys are unique (index as tie-break): the order does not depend on the sort or the threads.
  tbb::parallel_sort(keyed.begin(), keyed.end());
  std::vector<std::int32_t> order(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) order[i] = keyed[i].second;
  return order;
}

// Encoded vertex id: local id << 4 | partition; -1 for none.
inline std::int32_t encode(int p, std::int32_t local) { return local << kMaxPartitionBits | p; }

class LatticeBackend final : public FilterBackendImpl {
 public:
  explicit LatticeBackend(const FilterInput& in) : in_(in), n_(in.C.rows()) {
    const RowMatrixX3d scaled = ScaledPoints::scaled_positions(in);
    order_ = morton_order(scaled);
    blocks_ = (n_ + SimplexBlock::kMax - 1) / SimplexBlock::kMax;
    stride_ = static_cast<size_t>(blocks_) * SimplexBlock::kMax;
    resize_huge(x_, kD * stride_);
    std::fill(x_.begin(), x_.end(), 0.0f);
    resize_huge(signal_, stride_);
    const double mean_area = in.A.mean() > 0 ? in.A.mean() : 1.0;
    for (Index i = 0; i < n_; ++i) {
      const auto f = order_[i];
      for (int c = 0; c < 3; ++c) x_[c * stride_ + i] = static_cast<float>(scaled(f, c));
      const double a = in.A(f) / mean_area;
      signal_[i] = Float4{{static_cast<float>(in.N(f, 0) * a), static_cast<float>(in.N(f, 1) * a),
                           static_cast<float>(in.N(f, 2) * a), static_cast<float>(a)}};
    }
    for (Index i = n_; i < static_cast<Index>(stride_); ++i) signal_[i] = Float4{{0.0f, 0.0f, 0.0f, 0.0f}};
    resize_huge(replay_id_, stride_ * kR);
    resize_huge(replay_weight_, stride_ * kR);
    // One partition per thread (up to 16): every task finds the simplices of every face.
    const int threads = std::max(1, tbb::this_task_arena::max_concurrency());
    parts_.resize(static_cast<size_t>(std::min(threads, 1 << kMaxPartitionBits)));
  }

  void iterate(const RowMatrixX3d* guide, RowMatrixX3d& out, const std::function<void(double)>& progress) override {
    load_guide(guide);
    splat();
    progress(0.4);
    blur();
    progress(0.9);
    slice(out);
  }

 private:
  // Partitions own equal shares of remainder space [0, d+1): vertex (r, h) sits at r + h / 2^32.
  // Whole remainders fall to one partition, the one a boundary crosses is split by hash.
  int owner(int r, std::uint32_t h) const {
    return static_cast<int>(((std::uint64_t{static_cast<std::uint32_t>(r)} << 32 | h) * parts_.size()) / (std::uint64_t{kR} << 32));
  }
  // The remainders partition p owns any vertex of.
  int r_begin(int p) const { return static_cast<int>(p * kR / num_parts()); }
  int r_end(int p) const { return static_cast<int>(((p + 1) * kR + num_parts() - 1) / num_parts()); }
  // The hashes [first, first + count) of remainder r that partition p owns (count 2^32: all).
  std::pair<std::uint64_t, std::uint64_t> owned_hashes(int p, int r) const {
    const std::uint64_t unit = std::uint64_t{kR} << 32, np = parts_.size();
    const std::uint64_t x0 = (p * unit + np - 1) / np, x1 = ((p + 1) * unit + np - 1) / np;  // owner's x range
    const std::uint64_t r0 = std::uint64_t(r) << 32, r1 = r0 + (std::uint64_t{1} << 32);
    const std::uint64_t lo = std::max(x0, r0), hi = std::min(x1, r1);
    return {lo - r0, hi > lo ? hi - lo : 0};
  }
  static int remainder(const std::int32_t* key) { return ((key[0] % kR) + kR) % kR; }
  int num_parts() const { return static_cast<int>(parts_.size()); }

  void load_guide(const RowMatrixX3d* guide) {
    const bool zero = guide == nullptr || !std::isfinite(in_.sigma_r);
    const double inv = zero ? 0.0 : 1.0 / in_.sigma_r;
    tbb::parallel_for(tbb::blocked_range<Index>(0, n_, 8192), [&](const tbb::blocked_range<Index>& r) {
      for (Index i = r.begin(); i < r.end(); ++i) {
        const auto f = order_[i];
        for (int c = 0; c < 3; ++c) x_[(3 + c) * stride_ + i] = zero ? 0.0f : static_cast<float>((*guide)(f, c) * inv);
      }
    });
  }

  // Every task finds the simplex of every face and inserts the vertices its partition owns.
  // A lattice point's remainder r is its own (all its coordinates are ≡ r mod d+1), so a vertex only
  // ever receives splats as some face's vertex r: walking a block remainder by remainder, face by
  // face, keeps each vertex's sum in face order (the same for any number of partitions) while runs
  // of faces sharing their vertex r accumulate in a register, with no table lookup.
  void splat() {
    std::atomic<bool> out_of_range{false};
    tbb::parallel_for(tbb::blocked_range<int>(0, num_parts(), 1), [&](const tbb::blocked_range<int>& range) {
      for (int p = range.begin(); p < range.end(); ++p) {
        Partition& part = parts_[p];
        // First iteration: a guess (tables grow); then the previous iteration's count.
        const std::int32_t expected = last_size_.empty()
                                          ? static_cast<std::int32_t>(std::min<Index>(n_ / (6 * num_parts()), kMaxLocalVertices / 2))
                                          : last_size_[p];
        part.reset(expected + expected / 4);
        constexpr int kS = SimplexBlock::kMax;
        constexpr int kKS = SimplexBlock::kKeyStride;
        const int r0 = r_begin(p), r1 = r_end(p);
        std::pair<std::uint64_t, std::uint64_t> owned[kR];
        for (int r = r0; r < r1; ++r) owned[r] = owned_hashes(p, r);
        // The simplices of the next block are found, and its table slots prefetched, before the
        // current block is splatted.
        std::unique_ptr<SimplexBlock[]> blocks(new SimplexBlock[2]);
        auto prepare = [&](Index b, SimplexBlock& blk) {
          const size_t i0 = static_cast<size_t>(b) * kS;
          const int n = static_cast<int>(std::min<Index>(kS, n_ - static_cast<Index>(i0)));
          const float* x[kD];
          for (int c = 0; c < kD; ++c) x[c] = x_.data() + c * stride_ + i0;
          lattice_simplices(x, n, r0, r1, blk);
          for (int r = r0; r < r1; ++r) {
            const auto [first, count] = owned[r];
            for (int k = 0; k < n; ++k) {
              const std::uint32_t h = blk.hash[r][k];
              __builtin_prefetch(&part.slots[std::uint64_t{h} - first < count ? h & part.mask : 0]);
            }
          }
        };
        std::int32_t last_id[kR];
        std::uint32_t last_hash[kR];
        std::fill_n(last_id, kR, -1);
        std::fill_n(last_hash, kR, 0u);
        if (blocks_ > 0) prepare(0, blocks[0]);
        for (Index b = 0; b < blocks_; ++b) {
          const SimplexBlock& blk = blocks[b & 1];
          if (b + 1 < blocks_) prepare(b + 1, blocks[(b + 1) & 1]);
          const size_t i0 = static_cast<size_t>(b) * kS;
          const int n = static_cast<int>(std::min<Index>(kS, n_ - static_cast<Index>(i0)));
          for (int k = 0; k < n; ++k)
            if (!(blk.max_abs_elevated[k] <= kLatticeMaxElevated)) out_of_range = true;
          const Float4* sig = signal_.data() + i0;
          for (int r = r0; r < r1; ++r) {
            // This partition's vertices r of the block (all of them unless r is split), without a
            // branch per face.
            const std::uint32_t* hr = blk.hash[r];
            int faces[kS];
            int m = n;
            const auto [first, count] = owned[r];
            if (count == std::uint64_t{1} << 32) {
              for (int k = 0; k < n; ++k) faces[k] = k;
            } else {
              m = 0;
              for (int k = 0; k < n; ++k) {
                faces[m] = k;
                m += std::uint64_t{hr[k]} - first < count;
              }
            }
            const float* wr = blk.weight[r];
            const std::int32_t* kr = blk.key(r, 0);
            std::int32_t* rid = &replay_id_[(i0 * kR) + static_cast<size_t>(r) * kS];
            float* rw = &replay_weight_[(i0 * kR) + static_cast<size_t>(r) * kS];
            std::int32_t id = last_id[r];
            std::uint32_t id_hash = last_hash[r];
            Float4 acc = id >= 0 ? part.value[id] : Float4{};
            std::int32_t code = id >= 0 ? encode(p, id) : -1;
            for (int t = 0; t < m; ++t) {
              const int k = faces[t];
              // The vertex r of the previous face of this partition, else a lookup.
              const std::uint32_t h = hr[k];
              if (!(id >= 0 && id_hash == h && part.same_key<kKS>(id, kr + k))) {
                if (id >= 0) part.value[id] = acc;
                id = part.find_or_insert<kKS>(h, kr + k);
                id_hash = h;
                acc = part.value[id];
                code = encode(p, id);
              }
              const float w = wr[k];
              for (int c = 0; c < 4; ++c) acc.v[c] += w * sig[k].v[c];
              rid[k] = code;
              rw[k] = w;
            }
            if (id >= 0) part.value[id] = acc;
            last_id[r] = id;
            last_hash[r] = id_hash;
          }
          if (part.size >= kMaxLocalVertices)
            throw InvalidInputError("lattice backend: more than 2^27 lattice vertices in one partition (mesh too large)");
        }
      }
    });
    if (out_of_range)
      throw InvalidInputError("lattice backend: scaled coordinates too large for the lattice (sigma_s or sigma_r too small "
                              "for this mesh's extent)");
    last_size_.resize(parts_.size());
    offsets_.assign(parts_.size() + 1, 0);
    for (int p = 0; p < num_parts(); ++p) {
      last_size_[p] = parts_[p].size;
      offsets_[p + 1] = offsets_[p] + parts_[p].size;
    }
  }

  // Calls fn(p, begin, end) for ranges of local vertex ids covering every vertex, in parallel over
  // the concatenated partitions.
  template <class Fn>
  void for_each_vertex_range(const Fn& fn) {
    tbb::parallel_for(tbb::blocked_range<Index>(0, offsets_.back(), 2048), [&](const tbb::blocked_range<Index>& r) {
      int p = static_cast<int>(std::upper_bound(offsets_.begin(), offsets_.end(), r.begin()) - offsets_.begin()) - 1;
      for (Index g = r.begin(); g < r.end();) {
        while (g >= offsets_[p + 1]) ++p;
        const Index end = std::min<Index>(r.end(), offsets_[p + 1]);
        fn(p, static_cast<std::int32_t>(g - offsets_[p]), static_cast<std::int32_t>(end - offsets_[p]));
        g = end;
      }
    });
  }

  // Neighbours of every vertex along all d+1 directions, in one pass: vertex keys are read once,
  // and the lookups of a batch of vertices are issued (hashed, prefetched) before they are needed,
  // so their cache misses overlap. A vertex found as the next one of v along j has v as its
  // previous one: one lookup per pair.
  void find_neighbours() {
    for (Partition& part : parts_) {
      resize_huge(part.next, static_cast<size_t>(part.size) * kR);
      resize_huge(part.prev, static_cast<size_t>(part.size) * kR);
      std::fill(part.prev.begin(), part.prev.end(), -1);
    }
    // Linear hash of key + (1, ..., 1) - (d+1) e_j: the vertex's plus a constant per direction.
    std::uint32_t step[kR];
    std::uint32_t ones = 0;
    for (int c = 0; c < kD; ++c) ones += kLatticeHashMul[c];
    for (int j = 0; j < kR; ++j) step[j] = ones - (j < kD ? static_cast<std::uint32_t>(kD + 1) * kLatticeHashMul[j] : 0u);
    for_each_vertex_range([&](int p, std::int32_t v0, std::int32_t v1) {
      // Three stages a batch apart: hash and prefetch the home slot; read it and prefetch the key
      // it points to; compare keys and probe on.
      constexpr int kBatch = 8;
      Partition& part = parts_[p];
      struct Lookup {
        std::uint32_t hash;
        int owner;
      };
      Lookup batch[3][kBatch][kR];
      auto hash_stage = [&](std::int32_t b, Lookup (&l)[kBatch][kR]) {
        for (std::int32_t v = b; v < std::min(b + kBatch, v1); ++v) {
          // Every neighbour key is the key + 1 in all coordinates but one: remainder + 1.
          const int rn = (remainder(part.key(v)) + 1) % kR;
          const std::uint32_t lin = lattice_hash_linear(part.key(v));
          for (int j = 0; j < kR; ++j) {
            const std::uint32_t hj = lattice_hash_finish(lin + step[j]);
            const int q = owner(rn, hj);
            l[v - b][j] = {hj, q};
            __builtin_prefetch(&parts_[q].slots[hj & parts_[q].mask]);
          }
        }
      };
      auto slot_stage = [&](std::int32_t b, const Lookup (&l)[kBatch][kR]) {
        for (std::int32_t v = b; v < std::min(b + kBatch, v1); ++v)
          for (int j = 0; j < kR; ++j) {
            const Partition& q = parts_[l[v - b][j].owner];
            const Slot s = q.slots[l[v - b][j].hash & q.mask];
            if (s.id >= 0 && s.tag == l[v - b][j].hash) __builtin_prefetch(q.key(s.id));
          }
      };
      auto find_stage = [&](std::int32_t b, const Lookup (&l)[kBatch][kR]) {
        for (std::int32_t v = b; v < std::min(b + kBatch, v1); ++v) {
          const std::int32_t* key = part.key(v);
          for (int j = 0; j < kR; ++j) {
            std::int32_t nk[kD];
            for (int c = 0; c < kD; ++c) nk[c] = key[c] + 1;
            if (j < kD) nk[j] -= kD + 1;
            const int q = l[v - b][j].owner;
            const std::int32_t u = parts_[q].find(l[v - b][j].hash, nk);
            part.next[static_cast<size_t>(v) * kR + j] = u < 0 ? -1 : encode(q, u);
            if (u >= 0) parts_[q].prev[static_cast<size_t>(u) * kR + j] = encode(p, v);
          }
        }
      };
      for (std::int32_t b = v0; b < v1 + 2 * kBatch; b += kBatch) {
        const int stage = static_cast<int>(((b - v0) / kBatch) % 3);
        if (b < v1) hash_stage(b, batch[stage]);
        if (b - kBatch >= v0 && b - kBatch < v1) slot_stage(b - kBatch, batch[(stage + 2) % 3]);
        if (b - 2 * kBatch >= v0 && b - 2 * kBatch < v1) find_stage(b - 2 * kBatch, batch[(stage + 1) % 3]);
      }
    });
  }

  // [1 2 1] / 4 along each direction in turn; a neighbour that received no splat counts as zero.
  void blur() {
    find_neighbours();
    for (Partition& part : parts_) resize_huge(part.blurred, static_cast<size_t>(part.size));
    std::array<const Float4*, 1 << kMaxPartitionBits> src{};
    static const Float4 zero{{0.0f, 0.0f, 0.0f, 0.0f}};
    for (int j = 0; j < kR; ++j) {
      for (int p = 0; p < num_parts(); ++p) src[p] = parts_[p].value.data();
      for_each_vertex_range([&](int p, std::int32_t v0, std::int32_t v1) {
        Partition& part = parts_[p];
        for (std::int32_t v = v0; v < v1; ++v) {
          const std::int32_t a = part.next[static_cast<size_t>(v) * kR + j], b = part.prev[static_cast<size_t>(v) * kR + j];
          const Float4& va = a < 0 ? zero : src[a & kPartitionMask][a >> kMaxPartitionBits];
          const Float4& vb = b < 0 ? zero : src[b & kPartitionMask][b >> kMaxPartitionBits];
          const Float4& vc = part.value[v];
          Float4& o = part.blurred[v];
          for (int c = 0; c < 4; ++c) o.v[c] = 0.5f * vc.v[c] + 0.25f * (va.v[c] + vb.v[c]);
        }
      });
      for (Partition& part : parts_) part.value.swap(part.blurred);
    }
  }

  void slice(RowMatrixX3d& out) {
    std::array<const Float4*, 1 << kMaxPartitionBits> src{};
    for (int p = 0; p < num_parts(); ++p) src[p] = parts_[p].value.data();
    tbb::parallel_for(tbb::blocked_range<Index>(0, n_, 4096), [&](const tbb::blocked_range<Index>& range) {
      for (Index i = range.begin(); i < range.end(); ++i) {
        float s[4] = {0.0f, 0.0f, 0.0f, 0.0f};
        // Replay entries are stored block by block, remainder-major (as the splat writes them).
        const size_t base = static_cast<size_t>(i / SimplexBlock::kMax) * SimplexBlock::kMax * kR + i % SimplexBlock::kMax;
        for (int r = 0; r < kR; ++r) {
          const std::int32_t e = replay_id_[base + static_cast<size_t>(r) * SimplexBlock::kMax];
          const float w = replay_weight_[base + static_cast<size_t>(r) * SimplexBlock::kMax];
          const Float4& v = src[e & kPartitionMask][e >> kMaxPartitionBits];
          for (int c = 0; c < 4; ++c) s[c] += w * v.v[c];
        }
        const double len = std::sqrt(double(s[0]) * s[0] + double(s[1]) * s[1] + double(s[2]) * s[2]);
        const auto f = order_[i];
        // No weight at all (zero-area faces alone in their simplices): keep the input normal.
        if (len > 0.0 && std::isfinite(len) && s[3] > 0.0f) out.row(f) << s[0] / len, s[1] / len, s[2] / len;
        else out.row(f) = in_.N.row(f);
      }
    });
  }

  FilterInput in_;
  Index n_;
  std::vector<std::int32_t> order_;  // faces in spatial order
  Index blocks_ = 0;
  size_t stride_ = 0;
  std::vector<float> x_;             // kD blocks of stride_: scaled position, guide
  std::vector<Float4> signal_;       // (A n, A) / mean area
  std::vector<std::int32_t> replay_id_;  // kR per face (blocks of kMax faces, remainder-major): encoded vertex
  std::vector<float> replay_weight_;     // the same: barycentric weight
  std::vector<Partition> parts_;
  std::vector<std::int32_t> last_size_;
  std::vector<Index> offsets_;
};

}  // namespace

std::unique_ptr<FilterBackendImpl> make_lattice_backend(const FilterInput& input) {
  return std::make_unique<LatticeBackend>(input);
}

}  // namespace rgnf::detail
