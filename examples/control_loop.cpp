// A 1 kHz teleoperation loop: master position in, slave set point out, through the mapping
// (any model: the paper's spline, or the fold-free radial and flow models).
// Links workspan_core only (Eigen and the standard library). Usage: control_loop MAP.json
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <numbers>
#include <thread>

#include "mapping/mapping.h"
#include "mapping/mapping_file.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: control_loop MAP.json\n");
    return 2;
  }
  try {
    // Load once, before the loop: reading the file allocates, evaluating does not.
    const workspan::Mapping g = workspan::read_map(argv[1]);
    const Eigen::Vector3d centre = g.master_centre();
    const double radius = 0.5 * g.master_scale();

    using clock = std::chrono::steady_clock;
    auto tick = clock::now();
    double worst_us = 0.0;
    for (int k = 0; k < 1000; ++k) {  // one second of ticks
      tick += std::chrono::milliseconds(1);
      // Stand-in for the haptic device: the master traces a circle.
      const double a = 2.0 * std::numbers::pi * k / 1000.0;
      const Eigen::Vector3d master = centre + radius * Eigen::Vector3d(std::cos(a), std::sin(a), 0);

      const auto start = clock::now();
      Eigen::Vector3d slave;
      Eigen::Matrix3d J;  // dg/dx: how a hand movement moves the robot (det > 0: no fold)
      g.evaluate(master, slave, J);  // no heap allocation
      const double us = std::chrono::duration<double, std::micro>(clock::now() - start).count();
      worst_us = std::max(worst_us, us);

      if (k % 250 == 0)
        std::printf("tick %4d: slave set point %.6f %.6f %.6f\n", k, slave.x(), slave.y(),
                    slave.z());
      std::this_thread::sleep_until(tick);  // hand the set point to the slave's PID loop here
    }
    std::printf("worst evaluation time: %.2f us\n", worst_us);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "control_loop: %s\n", e.what());
    return 1;
  }
}
