#include "agglo/experiments/box_servo.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace agglo {

namespace {

double& component(Vec3& v, int axis) {
  return axis == 0 ? v.x : axis == 1 ? v.y : v.z;
}
double component(const Vec3& v, int axis) {
  return axis == 0 ? v.x : axis == 1 ? v.y : v.z;
}

}  // namespace

const char* to_string(ServoPhase phase) {
  switch (phase) {
    case ServoPhase::fast:
      return "fast";
    case ServoPhase::approach:
      return "approach";
    case ServoPhase::hold:
      return "hold";
    case ServoPhase::regulate:
      return "regulate";
  }
  return "?";
}

BoxServo::BoxServo(Simulation& sim, const Box& box, const BoxServoParams& params)
    : params_(params), approach_rate_(params.approach_strain_rate) {
  if (sim.steps_done() != 0) throw std::logic_error("BoxServo: the simulation has already run");
  first_wall_ = sim.walls().size();
  for (int axis = 0; axis < 3; ++axis)
    for (const double side : {-1.0, 1.0}) {
      PlanarWall w;
      w.name = std::string(side < 0 ? "-" : "+") + "xyz"[axis];
      component(w.normal, axis) = -side;  // towards the particles
      w.point = side < 0 ? box.lo : box.hi;
      w.friction = 0.0;
      sim.add_wall(w);
    }
  const ParticleStore& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    solid_volume_ += 4.0 / 3.0 * std::numbers::pi * p.radius[i] * p.radius[i] * p.radius[i];
  stress_ = measure_stress(sim);
  box_fraction_ = solid_volume_ / box.volume();
}

Box BoxServo::box(const Simulation& sim) const {
  const auto& w = sim.walls();
  return {{w[first_wall_].point.x, w[first_wall_ + 2].point.y, w[first_wall_ + 4].point.z},
          {w[first_wall_ + 1].point.x, w[first_wall_ + 3].point.y, w[first_wall_ + 5].point.z}};
}

Vec3 BoxServo::measure_stress(const Simulation& sim) const {
  const Vec3 size = box(sim).size();
  const double area[3] = {size.y * size.z, size.z * size.x, size.x * size.y};
  Vec3 s;
  for (int axis = 0; axis < 3; ++axis) {
    double pressing = 0.0;  // the two walls' forces along their inward normals (N)
    for (int side = 0; side < 2; ++side) {
      const PlanarWall& w = sim.walls()[first_wall_ + 2 * axis + side];
      pressing -= dot(w.force, w.normal);
    }
    component(s, axis) = 0.5 * pressing / area[axis];
  }
  return s;
}

void BoxServo::back_to_approach() {
  phase_ = ServoPhase::approach;
  integral_ = 0.0;
  approach_rate_ *= 0.5;
  ++false_jams_;
}

void BoxServo::update(Simulation& sim) {
  const Box b = box(sim);
  stress_ = measure_stress(sim);
  box_fraction_ = solid_volume_ / b.volume();
  const double target = params_.pressure, s = pressure();
  const double overshoot = params_.overshoot_pressure;
  if (phase_ == ServoPhase::fast &&
      (box_fraction_ >= params_.fast_until_fraction || s >= overshoot))
    phase_ = ServoPhase::approach;
  if (phase_ == ServoPhase::approach && s >= overshoot) phase_ = ServoPhase::hold;
  if (phase_ == ServoPhase::hold && s < target) back_to_approach();
  if (phase_ == ServoPhase::regulate) {
    low_time_ = s < params_.false_jam_fraction * target ? low_time_ + sim.dt() : 0.0;
    if (low_time_ > params_.hold_time) {
      low_time_ = 0.0;
      back_to_approach();
    }
  }

  switch (phase_) {
    case ServoPhase::fast:
      rate_ = params_.fast_strain_rate;
      break;
    case ServoPhase::approach:
      rate_ = approach_rate_;
      break;
    case ServoPhase::hold:
      rate_ = 0.0;
      break;
    case ServoPhase::regulate: {
      const double gain = 1.0 / (params_.modulus * params_.response_time);  // (1/(Pa s))
      // Integrates near the target only: the decompression from the overshoot is no lag to undo.
      if (params_.integral_responses > 0.0 && std::abs(target - s) < 0.5 * target) {
        integral_ += (target - s) * sim.dt() / (params_.integral_responses * params_.response_time);
        // No wind-up: the integral alone never asks for more than the rate limit.
        integral_ = std::clamp(integral_, -approach_rate_ / gain, approach_rate_ / gain);
      }
      rate_ = std::clamp(gain * (target - s + integral_), -approach_rate_, approach_rate_);
      break;
    }
  }

  strain_ += rate_ * sim.dt();

  // Walls: each moves towards the centre at e L / 2.
  const Vec3 size = b.size();
  for (int axis = 0; axis < 3; ++axis) {
    const double inward = 0.5 * rate_ * component(size, axis);
    for (int side = 0; side < 2; ++side) {
      PlanarWall& w = sim.walls()[first_wall_ + 2 * axis + side];
      w.velocity = inward * w.normal;
      // The particles follow the same strain (below), so a grain at rest in that frame keeps its
      // wall contact without damping: without this, the walls' dashpots pulled the grains at the
      // full wall speed while the packing expanded back from the overshoot, and at size ratio 5
      // that pull outweighed the elastic force (mean wall stress -4e5 Pa for a 1e4 Pa target),
      // so the servo never settled.
      w.frame_velocity = w.velocity;
    }
  }

  // Particles: the same homogeneous strain over this step, about the box centre.
  if (rate_ == 0.0) return;
  ParticleStore& p = sim.particles();
  const Vec3 c = b.centre();
  const double scale = 1.0 - rate_ * sim.dt();
  const std::size_t n = p.size();
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    p.x[i] = c.x + scale * (p.x[i] - c.x);
    p.y[i] = c.y + scale * (p.y[i] - c.y);
    p.z[i] = c.z + scale * (p.z[i] - c.z);
  }
}

}  // namespace agglo
