#include "avt/render/cloud_splat.h"

#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "avt/render/renderer.h"

namespace avt::render {

namespace {

// What the projection of four points needs, as SSE2 vectors.
struct Projection {
  __m128 m[16];  // the view-projection matrix's entries, row-major, each broadcast
  __m128 half_w, half_h, first_offset, lo, scale, eye[3], half, one, zero, depth_max, index_max, abs_mask;
  int mode, n, w, h;
};

Projection MakeProjection(const SplatView& v, int n) {
  Projection p;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) p.m[4 * r + c] = _mm_set1_ps(v.view_projection(r, c));
  }
  p.half_w = _mm_set1_ps(0.5f * static_cast<float>(v.width));
  p.half_h = _mm_set1_ps(0.5f * static_cast<float>(v.height));
  // the square's first pixel: the first whose centre is in [c - n/2, c + n/2), c the point's
  // window position snapped to 1/256 px (what llvmpipe does: measured, a 1-px point at x = 8.0
  // lights pixel 7, at 9.0 pixel 8), i.e. ceil(c - n/2 - 0.5)
  p.first_offset = _mm_set1_ps(0.5f + 0.5f * static_cast<float>(n));
  p.lo = _mm_set1_ps(v.range_min);
  p.scale = _mm_set1_ps(1.0f / std::max(v.range_max - v.range_min, 1e-9f));
  for (int i = 0; i < 3; ++i) p.eye[i] = _mm_set1_ps(v.eye_B[i]);
  p.half = _mm_set1_ps(0.5f);
  p.one = _mm_set1_ps(1.0f);
  p.zero = _mm_setzero_ps();
  p.depth_max = _mm_set1_ps(16777215.0f);  // GL's DEPTH_COMPONENT24
  p.index_max = _mm_set1_ps(255.0f);
  p.abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF));
  p.mode = static_cast<int>(v.coloring);
  p.n = n;
  p.w = v.width;
  p.h = v.height;
  return p;
}

// ceil(v) of each lane (|v| < 2^31): the truncation, one more where that was below v.
inline __m128i Ceil(__m128 v) {
  const __m128i t = _mm_cvttps_epi32(v);
  return _mm_sub_epi32(t, _mm_castps_si128(_mm_cmpgt_ps(v, _mm_cvtepi32_ps(t))));
}

// Four points (x, y, z, distance each) to their words and first pixels; returns the mask of those
// GL would keep (the centre in the clip volume; NaN not).
inline __attribute__((always_inline)) int Project4(const Projection& p, __m128 a, __m128 b, __m128 c, __m128 d, uint32_t word[4], int x0[4], int y0[4]) {
  _MM_TRANSPOSE4_PS(a, b, c, d);  // a: the four x, b: y, c: z, d: the distances
  auto row = [&](int r) {
    return _mm_add_ps(_mm_add_ps(_mm_mul_ps(p.m[4 * r], a), _mm_mul_ps(p.m[4 * r + 1], b)),
                      _mm_add_ps(_mm_mul_ps(p.m[4 * r + 2], c), p.m[4 * r + 3]));
  };
  const __m128 cx = row(0), cy = row(1), cz = row(2), cw = row(3);
  __m128 keep = _mm_cmpgt_ps(cw, p.zero);
  keep = _mm_and_ps(keep, _mm_cmple_ps(_mm_and_ps(cx, p.abs_mask), cw));
  keep = _mm_and_ps(keep, _mm_cmple_ps(_mm_and_ps(cy, p.abs_mask), cw));
  keep = _mm_and_ps(keep, _mm_cmple_ps(_mm_and_ps(cz, p.abs_mask), cw));
  const int mask = _mm_movemask_ps(keep);
  if (mask == 0) return 0;
  const __m128 inv = _mm_div_ps(p.one, cw);
  const __m128 xw = _mm_mul_ps(_mm_add_ps(_mm_mul_ps(cx, inv), p.one), p.half_w);
  const __m128 yw = _mm_mul_ps(_mm_add_ps(_mm_mul_ps(cy, inv), p.one), p.half_h);
  const __m128 zw = _mm_add_ps(_mm_mul_ps(_mm_mul_ps(cz, inv), p.half), p.half);
  __m128 value;
  if (p.mode == 0) {  // by depth: the distance from the eye
    const __m128 dx = _mm_sub_ps(a, p.eye[0]), dy = _mm_sub_ps(b, p.eye[1]), dz = _mm_sub_ps(c, p.eye[2]);
    value = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz)));
  } else {
    value = p.mode == 1 ? c : d;
  }
  // clamped to [0, 1]; a NaN becomes 0 (maxps returns its second operand), as the shader's clamp
  const __m128 t = _mm_min_ps(_mm_max_ps(_mm_mul_ps(_mm_sub_ps(value, p.lo), p.scale), p.zero), p.one);
  const __m128i depth = _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(zw, p.depth_max), p.half));
  const __m128i index = _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(t, p.index_max), p.half));
  const __m128 subpixel = _mm_set1_ps(256.0f), inv_subpixel = _mm_set1_ps(1.0f / 256.0f);
  const __m128 xs = _mm_mul_ps(_mm_cvtepi32_ps(_mm_cvtps_epi32(_mm_mul_ps(xw, subpixel))), inv_subpixel);
  const __m128 ys = _mm_mul_ps(_mm_cvtepi32_ps(_mm_cvtps_epi32(_mm_mul_ps(yw, subpixel))), inv_subpixel);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(word), _mm_or_si128(_mm_slli_epi32(depth, 8), index));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(x0), Ceil(_mm_sub_ps(xs, p.first_offset)));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(y0), Ceil(_mm_sub_ps(ys, p.first_offset)));
  return mask;
}

// One tile's records into its buffer (the tile's pixels from (ox, oy), pitch kTile), each square
// clipped to the tile's tw x th pixels. S: the square's side when known at compile time, else 0.
template <int S, typename Record>
void ZBufferTile(const Record* first, const Record* last, int size, int ox, int oy, int tw, int th, int pitch,
                 uint32_t* tile) {
  const int n = S > 0 ? S : size;
  for (const Record* b = first; b != last; ++b) {
    const int x0 = b->x - ox, y0 = b->y - oy;
    if (S > 0 && x0 >= 0 && y0 >= 0 && x0 + S <= tw && y0 + S <= th) {  // inside: no clipping
      uint32_t* row = tile + y0 * pitch + x0;
      for (int y = 0; y < S; ++y, row += pitch) {
        for (int x = 0; x < S; ++x) row[x] = std::min(row[x], b->word);
      }
      continue;
    }
    const int xa = std::max(x0, 0), xb = std::min(x0 + n, tw);
    const int ya = std::max(y0, 0), yb = std::min(y0 + n, th);
    for (int y = ya; y < yb; ++y) {
      uint32_t* row = tile + y * pitch;
      for (int x = xa; x < xb; ++x) row[x] = std::min(row[x], b->word);
    }
  }
}

}  // namespace

CloudSplat::CloudSplat(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 4u));
  parts_ = threads;
  shares_.resize(static_cast<size_t>(threads));
  tile_buffers_.assign(static_cast<size_t>(threads), std::vector<uint32_t>(kTile * kTile));
  for (int k = 1; k < threads; ++k) workers_.emplace_back([this, k] { Worker(k); });
}

CloudSplat::~CloudSplat() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (auto& t : workers_) t.join();
}

void CloudSplat::Worker(int part) {
  uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    Work(part);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --pending_;
    }
    done_.notify_one();
  }
}

void CloudSplat::Work(int part) {
  if (pass_ == 0) {
    Project(part);
  } else if (pass_ == 1) {
    Sort(part);
  } else {
    Resolve(part);
  }
}

void CloudSplat::Project(int part) {
  Share& share = shares_[static_cast<size_t>(part)];
  const size_t tiles = static_cast<size_t>(tiles_x_) * static_cast<size_t>(tiles_y_);
  share.count.assign(tiles, 0);
  // whole strides per share, so that the points taken are every stride-th of the cloud
  const size_t k = static_cast<size_t>(part), parts = static_cast<size_t>(parts_);
  const size_t steps = (count_ + stride_ - 1) / stride_;
  const size_t first = steps * k / parts, last = steps * (k + 1) / parts;  // in strides
  // room for every point once, and a margin for the squares that cross a tile's edge (grown
  // when a view has more)
  const size_t room = (last - first) + (last - first) / 8 + 64;
  if (share.projected.size() < room) {
    share.projected.resize(room);
    share.tile_of.resize(room);
  }
  Binned* out = share.projected.data();
  size_t kept = 0, capacity = share.projected.size();
  const Projection p = MakeProjection(view_, size_);
  uint16_t* tile_of = share.tile_of.data();
  uint32_t* count = share.count.data();
  const int tiles_x = tiles_x_, n = p.n, w = p.w, h = p.h;
  uint32_t word[4];
  int x0[4], y0[4];
  const CloudPoint* base = points_;
  const size_t s = stride_, step = 4 * stride_;  // floats from one taken point to the next
  for (size_t i = first; i < last; i += 4) {
    int mask;
    if (i + 4 <= last) {
      const float* q = &base[i * s].x;
      mask = Project4(p, _mm_loadu_ps(q), _mm_loadu_ps(q + step), _mm_loadu_ps(q + 2 * step), _mm_loadu_ps(q + 3 * step),
                      word, x0, y0);
    } else {  // the last one to three, padded with the last of them, the padding masked off
      __m128 v[4];
      for (size_t l = 0; l < 4; ++l) v[l] = _mm_loadu_ps(&base[std::min(i + l, last - 1) * s].x);
      mask = Project4(p, v[0], v[1], v[2], v[3], word, x0, y0) & ((1 << (last - i)) - 1);
    }
    for (; mask != 0; mask &= mask - 1) {
      const int l = __builtin_ctz(static_cast<unsigned>(mask));
      const int x = x0[l], y = y0[l];
      const int xa = x < 0 ? 0 : x, ya = y < 0 ? 0 : y;
      const int xb = std::min(x + n, w) - 1, yb = std::min(y + n, h) - 1;
      if (xa > xb || ya > yb) continue;
      const int tx0 = xa / kTile, tx1 = xb / kTile, ty0 = ya / kTile, ty1 = yb / kTile;  // non-negative: shifts
      const Binned b{word[l], static_cast<int16_t>(x), static_cast<int16_t>(y)};
      if ((((tx0 ^ tx1) | (ty0 ^ ty1)) == 0) & (kept < capacity)) {  // most squares: within one tile
        const int t = ty0 * tiles_x + tx0;
        out[kept] = b;
        tile_of[kept++] = static_cast<uint16_t>(t);
        ++count[t];
        continue;
      }
      for (int ty = ty0; ty <= ty1; ++ty) {  // across a tile's edge: once in each tile it touches
        for (int tx = tx0; tx <= tx1; ++tx) {
          if (kept == capacity) {
            share.projected.resize(2 * capacity + 64);
            share.tile_of.resize(2 * capacity + 64);
            capacity = share.projected.size();
            out = share.projected.data();
            tile_of = share.tile_of.data();
          }
          const int t = ty * tiles_x + tx;
          out[kept] = b;
          tile_of[kept++] = static_cast<uint16_t>(t);
          ++count[t];
        }
      }
    }
  }
  share.kept = kept;
}

void CloudSplat::Sort(int part) {
  Share& share = shares_[static_cast<size_t>(part)];
  uint32_t* next = share.count.data();  // where this share's next record of each tile goes
  Binned* sorted = sorted_.data();
  const Binned* in = share.projected.data();
  const uint16_t* tile_of = share.tile_of.data();
  for (size_t r = 0; r < share.kept; ++r) sorted[next[tile_of[r]]++] = in[r];
}

void CloudSplat::Resolve(int part) {
  uint32_t* tile = tile_buffers_[static_cast<size_t>(part)].data();
  const int w = view_.width, h = view_.height, tiles = tiles_x_ * tiles_y_;
  for (int t = part; t < tiles; t += parts_) {
    const int ox = (t % tiles_x_) * kTile, oy = (t / tiles_x_) * kTile;
    const int tw = std::min(kTile, w - ox), th = std::min(kTile, h - oy);
    std::fill(tile, tile + kTile * kTile, kEmpty);
    const Binned* first = sorted_.data() + tile_first_[static_cast<size_t>(t)];
    const Binned* last = sorted_.data() + tile_first_[static_cast<size_t>(t) + 1];
    switch (size_) {
      case 1: ZBufferTile<1>(first, last, size_, ox, oy, tw, th, kTile, tile); break;
      case 2: ZBufferTile<2>(first, last, size_, ox, oy, tw, th, kTile, tile); break;
      case 3: ZBufferTile<3>(first, last, size_, ox, oy, tw, th, kTile, tile); break;
      default: ZBufferTile<0>(first, last, size_, ox, oy, tw, th, kTile, tile); break;
    }
    for (int y = 0; y < th; ++y) {
      std::memcpy(result_.data() + static_cast<size_t>(oy + y) * static_cast<size_t>(w) + ox, tile + y * kTile,
                  static_cast<size_t>(tw) * sizeof(uint32_t));
    }
  }
}

const std::vector<uint32_t>& CloudSplat::Splat(const CloudPoint* points, size_t n, const SplatView& view, size_t stride) {
  points_ = points;
  count_ = points ? n : 0;
  stride_ = stride < 1 ? 1 : stride;
  view_ = view;
  // a viewport beyond int16 pixel coordinates is not one a display has
  view_.width = std::clamp(view.width, 0, 16384);
  view_.height = std::clamp(view.height, 0, 16384);
  size_ = std::clamp(static_cast<int>(std::lround(view.point_size)), 1, 16);
  tiles_x_ = (view_.width + kTile - 1) / kTile;
  tiles_y_ = (view_.height + kTile - 1) / kTile;
  result_.resize(static_cast<size_t>(view_.width) * static_cast<size_t>(view_.height));
  const size_t tiles = static_cast<size_t>(tiles_x_) * static_cast<size_t>(tiles_y_);
  for (int pass = 0; pass < 3; ++pass) {
    pass_ = pass;
    if (!workers_.empty()) {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_ = static_cast<int>(workers_.size());
      ++generation_;
    }
    start_.notify_all();
    Work(0);
    {
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [&] { return pending_ == 0; });
    }
    if (pass == 0) {  // where each share's records of each tile go: tile by tile, share by share
      tile_first_.assign(tiles + 1, 0);
      uint32_t at = 0;
      for (size_t t = 0; t < tiles; ++t) {
        tile_first_[t] = at;
        for (Share& share : shares_) {
          const uint32_t c = share.count[t];
          share.count[t] = at;
          at += c;
        }
      }
      tile_first_[tiles] = at;
      if (sorted_.size() < at) sorted_.resize(at);
    }
  }
  return result_;
}

}  // namespace avt::render
