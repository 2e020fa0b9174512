// Test helper: a synthetic multi-step walk for the walk figures, and the reference interpolation of
// its frames. A five-link biped (Table 2 lengths) alternates right and left single-support phases;
// in each phase the stance leg sweeps from −α to +α about its foot with a slight knee bend, the
// swing leg mirrors it with the knee bent mid-step, the torso sways; each step's poses are offset
// by the world position of its stance foot, the sum of the previous steps' touchdown points.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "runtime/plot/walk_figure.h"

namespace bipedlqr::plot::testing {

struct SyntheticWalk {
  int steps = 4;
  double step_time = 0.5;  ///< s per step
  double dt = 0.01;        ///< s between frames
  double jitter = 0.0;     ///< × dt: frame times t_i = i dt + jitter dt sin(i) (uneven, increasing)
  double alpha = 0.3;      ///< rad, the stance leg's half sweep
  double start_x = 0.0;    ///< m, the first stance foot
};

inline WalkFigureInput synthetic_walk(const SyntheticWalk& w = {}) {
  constexpr double kPi = 3.14159265358979323846;
  const double shank = 0.4403, thigh = 0.4222, torso = 0.8462;
  WalkFigureInput in;
  in.link_names = {"torso", "right_thigh", "right_shank", "left_thigh", "left_shank"};
  in.trunk = 0;
  in.title = "Synthetic walk";
  const double total = w.steps * w.step_time;
  const int count = static_cast<int>(std::lround(total / w.dt));
  // The pose of step k at phase s in [0, 1], in its stance frame, and where its swing foot lands.
  auto pose = [&](int k, double s, double& landing) {
    const bool right_stance = k % 2 == 0;
    const double phi = w.alpha * (2.0 * s - 1.0);
    const double bend = 0.1 * std::sin(kPi * s);
    const std::array<double, 2> foot{0.0, 0.0};
    const std::array<double, 2> knee{foot[0] + shank * std::sin(phi), foot[1] + shank * std::cos(phi)};
    const std::array<double, 2> hip{knee[0] + thigh * std::sin(phi - bend), knee[1] + thigh * std::cos(phi - bend)};
    const double lean = 0.05 * std::sin(2.0 * kPi * s);
    const std::array<double, 2> head{hip[0] + torso * std::sin(lean), hip[1] + torso * std::cos(lean)};
    const double theta = w.alpha * (2.0 * s - 1.0);
    const double swing_bend = 0.6 * std::sin(kPi * s);
    const std::array<double, 2> sknee{hip[0] + thigh * std::sin(theta), hip[1] - thigh * std::cos(theta)};
    const std::array<double, 2> sfoot{sknee[0] + shank * std::sin(theta - swing_bend),
                                      sknee[1] - shank * std::cos(theta - swing_bend)};
    landing = sfoot[0];
    std::vector<std::array<double, 4>> links(5);
    links[0] = {head[0], head[1], hip[0], hip[1]};
    const std::array<double, 4> stance_thigh{hip[0], hip[1], knee[0], knee[1]};
    const std::array<double, 4> stance_shank{knee[0], knee[1], foot[0], foot[1]};
    const std::array<double, 4> swing_thigh{hip[0], hip[1], sknee[0], sknee[1]};
    const std::array<double, 4> swing_shank{sknee[0], sknee[1], sfoot[0], sfoot[1]};
    links[1] = right_stance ? stance_thigh : swing_thigh;
    links[2] = right_stance ? stance_shank : swing_shank;
    links[3] = right_stance ? swing_thigh : stance_thigh;
    links[4] = right_stance ? swing_shank : stance_shank;
    return links;
  };
  std::vector<double> origin(w.steps, w.start_x);
  for (int k = 1; k < w.steps; ++k) {
    double landing = 0.0;
    pose(k - 1, 1.0, landing);
    origin[k] = origin[k - 1] + landing;
  }
  for (int k = 0; k < w.steps; ++k) in.step_starts.push_back(k * w.step_time);
  for (int i = 0; i <= count; ++i) {
    const double t = i == count ? total : i * w.dt + w.jitter * w.dt * std::sin(static_cast<double>(i));
    const int k = std::min(static_cast<int>(std::floor(t / w.step_time)), w.steps - 1);
    double landing = 0.0;
    WalkFrame frame;
    frame.time = t;
    frame.links = pose(k, (t - k * w.step_time) / w.step_time, landing);
    for (auto& link : frame.links) {
      link[0] += origin[k];
      link[2] += origin[k];
    }
    in.frames.push_back(frame);
  }
  return in;
}

/// The input's end points at time t, linear between the frames around it (a linear scan: the
/// reference the figures' own interpolation is checked against).
inline std::vector<std::array<double, 4>> reference_pose(const WalkFigureInput& in, double t) {
  const auto& f = in.frames;
  if (t <= f.front().time) return f.front().links;
  for (std::size_t i = 0; i + 1 < f.size(); ++i) {
    if (t <= f[i + 1].time) {
      const double w = (t - f[i].time) / (f[i + 1].time - f[i].time);
      std::vector<std::array<double, 4>> links = f[i].links;
      for (std::size_t l = 0; l < links.size(); ++l) {
        for (int c = 0; c < 4; ++c) links[l][c] += w * (f[i + 1].links[l][c] - f[i].links[l][c]);
      }
      return links;
    }
  }
  return f.back().links;
}

}  // namespace bipedlqr::plot::testing
