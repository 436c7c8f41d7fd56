// Every point of the cloud into the view on the CPU: the cloud path that does not pay a software
// renderer's per-vertex cost (llvmpipe spends ~0.3 µs a GL_POINTS vertex on these 2 cores; this
// spends a few ns a point). Each point is projected with the view's matrix, clipped by its centre
// as GL clips a point, and written as a square of `point_size` pixels into a z-buffer of packed
// 32-bit words: the window depth in the high 24 bits (GL's DEPTH_COMPONENT24 fixed point) and the
// colormap index in the low 8. The smallest word wins, so the nearest point of a pixel is kept and
// the buffer is merged across threads by a plain minimum. The renderer uploads the words as one
// integer texture and resolves them in a full-screen pass that writes gl_FragDepth, so the depth
// test against the meshes already drawn gives the occlusion the GL points had.
//
// The z-buffer is written in cache-sized pieces whatever the cloud's order (a cloud sampled at
// random over the surfaces missed the cache on nearly every point when written straight into the
// 3.7 MB view: ~13 ns a point, and a second thread gained nothing): the points are projected four
// at a time (SSE2) into a list of 8-byte records, counted by the 64 x 64-pixel tile their square
// touches, sorted by tile (a counting sort), and each tile is z-buffered in a 16 KB buffer of its
// own and copied out. The work is split over `threads` (the caller's thread and threads - 1
// workers kept for the splatter's life): a share of the points each in the first two passes,
// every threads-th tile each in the last; no pixel is written by two. Allocates only when the
// cloud or the view grows. Not thread-safe: one caller (the render thread).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "avt/render/colormap.h"

namespace avt::render {

struct CloudPoint;

struct SplatView {
  Eigen::Matrix4f view_projection = Eigen::Matrix4f::Identity();  // B -> GL clip space
  Eigen::Vector3f eye_B = Eigen::Vector3f::Zero();                // for CloudColoring::kDepth
  CloudColoring coloring = CloudColoring::kDistanceToModel;
  float range_min = 0.0f, range_max = 0.05f;  // m: the colormap's ends
  float point_size = 2.0f;                    // px, as gl_PointSize (rounded, 1..16)
  int width = 0, height = 0;                  // the viewport, px
};

class CloudSplat {
 public:
  static constexpr uint32_t kEmpty = 0xFFFFFFFFu;  // a pixel no point reached

  // threads: 0 picks the hardware's count (at most 4); 1 splats on the caller's thread alone.
  explicit CloudSplat(int threads = 0);
  ~CloudSplat();
  CloudSplat(const CloudSplat&) = delete;
  CloudSplat& operator=(const CloudSplat&) = delete;

  // Splats points[0, n) (every stride-th one) and returns the merged buffer: width x height words,
  // rows bottom to top (GL's window order). Valid until the next call.
  const std::vector<uint32_t>& Splat(const CloudPoint* points, size_t n, const SplatView& view, size_t stride = 1);

  // The packed word's parts, as the resolve shader reads them.
  static double Depth(uint32_t word) { return static_cast<double>(word >> 8) / 16777215.0; }
  static int ColormapIndex(uint32_t word) { return static_cast<int>(word & 0xFFu); }

 private:
  static constexpr int kTile = 64;  // px, the side of a tile
  struct Binned {                   // a projected point: its word and its square's first pixel
    uint32_t word;
    int16_t x, y;
  };
  struct Share {                    // one thread's points
    std::vector<Binned> projected;  // in the cloud's order (a square across tiles once per tile)
    std::vector<uint16_t> tile_of;  // each record's tile
    size_t kept = 0;                // the records of this call
    std::vector<uint32_t> count;    // records per tile, then (pass 2) where the next one goes
  };
  void Work(int part);  // one thread's share of the current pass
  void Worker(int part);
  void Project(int part);
  void Sort(int part);
  void Resolve(int part);

  int parts_ = 1;
  std::vector<Share> shares_;
  std::vector<Binned> sorted_;       // by tile; tile t's from tile_first_[t] to tile_first_[t + 1]
  std::vector<uint32_t> tile_first_;
  std::vector<uint32_t> result_;
  std::vector<std::vector<uint32_t>> tile_buffers_;  // one tile's z-buffer per thread
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  // the job of the current Splat call
  const CloudPoint* points_ = nullptr;
  size_t count_ = 0, stride_ = 1;
  SplatView view_;
  int size_ = 2;  // the square's side, px
  int tiles_x_ = 0, tiles_y_ = 0;
  int pass_ = 0;  // 0 project and count, 1 sort by tile, 2 z-buffer the tiles
};

}  // namespace avt::render
