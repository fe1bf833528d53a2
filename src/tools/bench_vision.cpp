// `topspin bench vision`: detection + triangulation time per stereo pair (Google Benchmark),
// with the region of interest and full frame, on rendered frames of the default scene; then
// the triangulation RMSE, detection rate and false detections over rendered shots.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>

#include "bench.h"
#include "topspin/sim/render.h"
#include "topspin/sim/scene.h"
#include "topspin/vision/stereo_pipeline.h"

namespace topspin {
namespace cli {
namespace {

std::string g_rig_path;

/// config/cameras.yaml: --rig, else ./config, else the catkin source beside the devel space.
std::string findRig(const std::string& given) {
  if (!given.empty()) return given;
  if (std::ifstream("config/cameras.yaml").good()) return "config/cameras.yaml";
  char exe[4096] = {0};
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  if (n > 0) {
    std::string dir(exe, static_cast<std::size_t>(n));
    dir = dir.substr(0, dir.find_last_of('/'));  // .ws/devel/lib/topspin
    const std::string p = dir + "/../../../src/topspin/config/cameras.yaml";
    if (std::ifstream(p).good()) return p;
  }
  throw UsageError("cannot find config/cameras.yaml; pass --rig FILE");
}

struct Frames {
  std::unique_ptr<sim::SceneRenderer> renderer;
  std::vector<sim::RenderedFrame> frames;
  std::vector<cv::Mat> empty;  ///< one noisy empty image per camera (background)
  double period = 0.0;         ///< sequence duration, added to stamps on each replay [s]
};

const Frames& frames() {
  static const Frames f = [] {
    Frames out;
    out.renderer = std::make_unique<sim::SceneRenderer>(vision::loadRig(g_rig_path).cameras);
    const physics::Propagator prop(physics::preset("topspin"));
    physics::BallState s0;  // a rally ball across the whole table
    s0.p = Eigen::Vector3d(1.5, 0.3, 0.3);
    s0.v = Eigen::Vector3d(-7.0, -0.4, 1.5);
    s0.w = Eigen::Vector3d(0, -100, 0);
    std::mt19937_64 rng(3);
    out.frames = sim::renderFlight(*out.renderer, prop, s0, 0.4, 150.0, rng);
    out.empty = out.renderer->render({}, rng);
    out.period = out.frames.size() / 150.0 + 1.0;
    return out;
  }();
  return f;
}

/// `defer`: the pipeline of StereoTriangulation, whose background update (every 4th frame)
/// runs after the observation is published: timed apart (counter background_us, per frame).
void pipelineBench(benchmark::State& st, bool roi, bool defer = false) {
  const Frames& f = frames();
  vision::PipelineParams p;
  p.use_roi = roi;
  p.defer_background = defer;
  vision::StereoPipeline pipe(f.renderer->cameras(), p);
  for (std::size_t i = 0; i < f.empty.size(); ++i) pipe.setBackground(i, f.empty[i]);
  const std::vector<std::string> enc(f.empty.size(), "bgr8");
  std::size_t k = 0;
  double offset = 0.0;
  long obs = 0, n = 0;
  double background_s = 0.0;
  for (auto _ : st) {
    const auto& fr = f.frames[k];
    const auto r = pipe.process(fr.stamp + offset, fr.images, enc);
    obs += r.status == vision::FrameStatus::kObservation;
    ++n;
    if (defer) {
      st.PauseTiming();
      const auto t0 = std::chrono::steady_clock::now();
      pipe.updateBackgrounds();
      background_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      st.ResumeTiming();
    }
    if (++k == f.frames.size()) {
      k = 0;
      offset += f.period;
    }
  }
  st.counters["observed"] = static_cast<double>(obs) / std::max(1L, n);
  if (defer) st.counters["background_us"] = 1e6 * background_s / std::max(1L, n);
}
void BM_Roi(benchmark::State& st) { pipelineBench(st, true); }
void BM_RoiDeferred(benchmark::State& st) { pipelineBench(st, true, true); }
void BM_Full(benchmark::State& st) { pipelineBench(st, false); }
void BM_Triangulate(benchmark::State& st) {
  const Frames& f = frames();
  std::vector<vision::View> views;
  for (const auto& cam : f.renderer->cameras()) {
    vision::View v;
    v.camera = &cam;
    cam.project(f.frames[10].truth, &v.pixel);
    v.pixel += Eigen::Vector2d(0.1, -0.1);
    views.push_back(v);
  }
  for (auto _ : st) benchmark::DoNotOptimize(vision::triangulate(views).position.x());
}
void BM_Render(benchmark::State& st) {
  const Frames& f = frames();
  std::mt19937_64 rng(1);
  const std::vector<std::vector<Eigen::Vector3d>> ball = {{f.frames[10].truth}};
  for (auto _ : st) benchmark::DoNotOptimize(f.renderer->render(ball, rng)[0].data);
}
BENCHMARK(BM_Roi)->Name("vision/detect_triangulate_pair_roi")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RoiDeferred)->Name("vision/detect_triangulate_pair_roi_background_after")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Full)->Name("vision/detect_triangulate_pair_full_frame")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Triangulate)->Name("vision/triangulate_dlt_ceres_2_views")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Render)->Name("vision/render_pair")->Unit(benchmark::kMicrosecond);

/// Triangulation accuracy over rendered shots of the default scene.
void accuracy(int shots, std::uint64_t seed) {
  const Frames& f = frames();
  const physics::Model model = physics::preset("topspin");
  const physics::Propagator prop(model);
  sim::ShotConfig sc;
  sc.shots = shots;
  sc.seed = seed;
  std::mt19937_64 rng(seed);
  long visible = 0, detected = 0, wrong = 0, empty_frames = 0, false_obs = 0;
  double sq = 0.0;
  const std::vector<std::string> enc(f.empty.size(), "bgr8");
  for (const auto& s0 : sim::generateShots(sc, model)) {
    vision::StereoPipeline pipe(f.renderer->cameras());
    for (std::size_t i = 0; i < f.empty.size(); ++i) pipe.setBackground(i, f.empty[i]);
    const sim::ShotTruth truth = sim::flyShot("s", s0, model);
    double t_last = 0.0;
    for (const auto& fr : sim::renderFlight(*f.renderer, prop, s0, truth.hit.before.t + 0.03,
                                            150.0, rng)) {
      t_last = fr.stamp;
      const auto r = pipe.process(fr.stamp, fr.images, enc);
      bool vis = true;
      for (const auto& cam : f.renderer->cameras()) {
        Eigen::Vector2d px;
        vis = vis && cam.project(fr.truth, &px) && cam.inImage(px, 4.0);
      }
      const bool ok = r.status == vision::FrameStatus::kObservation;
      const double e = ok ? (r.observation.position - fr.truth).norm() : 0.0;
      if (ok && e > 0.02) ++wrong;
      if (!vis) continue;
      ++visible;
      if (!ok) continue;
      ++detected;
      sq += e * e;
    }
    // Frames after the ball has left: the empty scene must give nothing.
    for (int k = 1; k <= 10; ++k) {
      ++empty_frames;
      const auto r = pipe.process(t_last + k / 150.0, f.renderer->render({}, rng), enc);
      false_obs += r.status == vision::FrameStatus::kObservation;
    }
  }
  std::printf("\naccuracy over %d rendered shots (seed %llu, 640x480, 150 Hz, default rig):\n",
              shots, static_cast<unsigned long long>(seed));
  std::printf("  triangulation_rmse_m      %.5f  (target <= 0.002)\n",
              detected ? std::sqrt(sq / detected) : NAN);
  std::printf("  detection rate            %.4f  (%ld of %ld frames with the ball in view)\n",
              visible ? static_cast<double>(detected) / visible : NAN, detected, visible);
  std::printf("  observations > 2 cm off   %ld\n", wrong);
  std::printf("  false observations        %ld of %ld frames without a ball\n", false_obs,
              empty_frames);
}

int run(const std::vector<std::string>& argv) {
  std::vector<std::string> gb;
  int shots = 10;
  long seed = 1;
  std::string rig;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("usage: topspin bench vision [--shots N] [--seed S] [--rig FILE] "
                  "[--benchmark_* flags]\n"
                  "Detection + triangulation time per stereo pair (ROI and full frame) on\n"
                  "rendered frames; then triangulation RMSE, detection rate and false\n"
                  "detections over N rendered shots (default 10) of the default scene.\n");
      return 0;
    }
    auto value = [&](const std::string& flag) {
      if (i + 1 >= argv.size()) throw UsageError(flag + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--shots") {
        shots = std::stoi(value(a));
        if (shots < 1 || shots > 1000) throw UsageError("--shots must be in 1..1000");
      } else if (a == "--seed") {
        seed = std::stol(value(a));
      } else if (a == "--rig") {
        rig = value(a);
      } else if (a.rfind("--benchmark_", 0) == 0) {
        gb.push_back(a);
      } else {
        throw UsageError("unknown flag " + a);
      }
    } catch (const std::logic_error&) {
      throw UsageError(a + " needs an integer");
    }
  }
  g_rig_path = findRig(rig);
  try {
    frames();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "topspin bench vision: error: %s\n", e.what());
    return 1;
  }
  runGoogleBenchmarks("vision/", gb);
  accuracy(shots, static_cast<std::uint64_t>(seed));
  return 0;
}

BenchRegistrar reg("vision", "detection + triangulation time per stereo pair, RMSE", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
