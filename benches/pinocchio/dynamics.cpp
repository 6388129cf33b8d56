// Pinocchio's time for the work of crates/hexapod-dyn/benches/dynamics.rs: rnea, mass matrix
// (crba) and forward dynamics (aba) of the floating-base PhantomX from assets/phantomx.urdf,
// and of one leg with its hip fixed, at the same state. Built and run by
// scripts/bench_pinocchio.sh (g++ -O3 -march=native, header-only algorithms); the models come
// from Pinocchio's own URDF parser, saved as text archives by that script.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>

namespace pin = pinocchio;

// Median over 15 batches of the time per call (ns), each batch running about 50 ms.
template <typename F> double median_ns(F &&work) {
  using clock = std::chrono::steady_clock;
  long calls = 1;
  for (;;) {
    auto start = clock::now();
    for (long i = 0; i < calls; ++i) work();
    double seconds = std::chrono::duration<double>(clock::now() - start).count();
    if (seconds > 0.05) break;
    calls *= 2;
  }
  std::vector<double> times;
  for (int batch = 0; batch < 15; ++batch) {
    auto start = clock::now();
    for (long i = 0; i < calls; ++i) work();
    times.push_back(std::chrono::duration<double, std::nano>(clock::now() - start).count() / calls);
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

// Keeps a result alive so that the compiler cannot drop the work.
template <typename T> void keep(const T &value) { asm volatile("" : : "g"(&value) : "memory"); }

int main(int argc, char **argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: dynamics FLOATING_MODEL.txt FIXED_MODEL.txt\n");
    return 2;
  }
  pin::Model model;
  model.loadFromText(argv[1]);
  model.gravity.linear(Eigen::Vector3d(0, 0, -9.81));
  pin::Data data(model);

  // The state of benches/dynamics.rs: our joints are leg-major, Pinocchio orders them by name.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq), v(model.nv), a(model.nv);
  Eigen::Quaterniond base(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                          Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitY()) *
                          Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()));
  q.head<3>() << 0.1, -0.2, 0.15;
  q.segment<4>(3) << base.x(), base.y(), base.z(), base.w();
  const char *parts[3] = {"coxa", "femur", "tibia"};
  for (int i = 0; i < 24; ++i) {
    v[i] = std::cos(1.3 * i);
    a[i] = std::sin(0.9 * i);
  }
  Eigen::VectorXd v_ours = v, a_ours = a;
  for (int leg = 0; leg < 6; ++leg)
    for (int j = 0; j < 3; ++j) {
      int ours = 3 * leg + j;
      std::string name = "leg" + std::to_string(leg + 1) + "_" + parts[j] + "_joint";
      const auto &joint = model.joints[model.getJointId(name)];
      q[joint.idx_q()] = 0.8 * std::sin(0.7 * ours);
      v[joint.idx_v()] = v_ours[6 + ours];
      a[joint.idx_v()] = a_ours[6 + ours];
    }
  Eigen::VectorXd tau = pin::rnea(model, data, q, v, a);

  std::printf("| pinocchio %s, C++ -O3 | ns per call |\n|---|---:|\n", PINOCCHIO_VERSION);
  std::printf("| rnea_floating_base | %.0f |\n", median_ns([&] { keep(pin::rnea(model, data, q, v, a)); }));
  std::printf("| crba_floating_base | %.0f |\n", median_ns([&] { keep(pin::crba(model, data, q, pin::Convention::WORLD)); }));
  std::printf("| crba_floating_base (LOCAL convention) | %.0f |\n", median_ns([&] { keep(pin::crba(model, data, q, pin::Convention::LOCAL)); }));
  std::printf("| forward_dynamics_floating_base (aba) | %.0f |\n", median_ns([&] { keep(pin::aba(model, data, q, v, tau, pin::Convention::WORLD)); }));
  std::printf("| forward_dynamics_floating_base (aba, LOCAL) | %.0f |\n", median_ns([&] { keep(pin::aba(model, data, q, v, tau, pin::Convention::LOCAL)); }));

  // One leg with its hip fixed: the fixed-base model with every joint but leg 1's locked.
  pin::Model fixed;
  fixed.loadFromText(argv[2]);
  fixed.gravity.linear(Eigen::Vector3d(0, 0, -9.81));
  std::vector<pin::JointIndex> locked;
  for (pin::JointIndex id = 1; id < (pin::JointIndex)fixed.njoints; ++id)
    if (fixed.names[id].rfind("leg1_", 0) != 0) locked.push_back(id);
  pin::Model leg = pin::buildReducedModel(fixed, locked, pin::neutral(fixed));
  pin::Data leg_data(leg);
  Eigen::Vector3d lq(0.0, 0.8 * std::sin(0.7), 0.8 * std::sin(1.4)), lv = v_ours.segment<3>(6), la = a_ours.segment<3>(6);
  Eigen::VectorXd ltau = pin::rnea(leg, leg_data, lq, lv, la);
  std::printf("| rnea_one_leg | %.0f |\n", median_ns([&] { keep(pin::rnea(leg, leg_data, lq, lv, la)); }));
  std::printf("| crba_one_leg | %.0f |\n", median_ns([&] { keep(pin::crba(leg, leg_data, lq, pin::Convention::WORLD)); }));
  std::printf("| crba_one_leg (LOCAL convention) | %.0f |\n", median_ns([&] { keep(pin::crba(leg, leg_data, lq, pin::Convention::LOCAL)); }));
  std::printf("| forward_dynamics_one_leg (aba) | %.0f |\n", median_ns([&] { keep(pin::aba(leg, leg_data, lq, lv, ltau, pin::Convention::WORLD)); }));
  std::printf("| forward_dynamics_one_leg (aba, LOCAL) | %.0f |\n", median_ns([&] { keep(pin::aba(leg, leg_data, lq, lv, ltau, pin::Convention::LOCAL)); }));
  return 0;
}
