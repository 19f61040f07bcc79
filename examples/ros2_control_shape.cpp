// The shape of a ros2_control controller around motionforce's C interface:
// on_configure builds the controller from a configuration and sizes every
// buffer, update(time, period) reads the state, calls the controller and
// writes the command, allocating nothing. It has no ROS dependency: the
// state and command interfaces are plain arrays here, and a toy plant
// (which stays on the circle the scenario's arm is constrained to) stands in
// for the hardware.
//
// Built with CMake against the C library the Python package installs
// (examples/CMakeLists.txt: find_package(motionforce CONFIG)):
//
//     cmake -S examples -B build -Dmotionforce_DIR="$(python -m motionforce.c --cmake-dir)"
//     cmake --build build
//     ./build/ros2_control_shape python/motionforce/scenarios/paper-holonomic.toml
//
// or with the flags it prints: g++ -std=c++17 examples/ros2_control_shape.cpp
// $(python -m motionforce.c --include --libs) -o shape. tests/capi.rs compiles
// and runs it against the crate's own build, tests/test_c_library.py through
// CMake against an installed package, its last torque checked bit for bit.
#include "motionforce.h"

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

enum class CallbackReturn { SUCCESS, FAILURE, ERROR };

// What ros2_control's controller_interface::return_type says about an update.
enum class ReturnType { OK, ERROR };

struct Deleter {
  void operator()(mf_controller* c) const { mf_controller_free(c); }
};

class MotionForceController {
 public:
  // Built from the TOML text of a whole configuration (in a real controller,
  // a parameter naming the file).
  CallbackReturn on_configure(const std::string& toml) {
    char err[512];
    ctrl_.reset(mf_controller_new(toml.c_str(), err, sizeof err));
    if (!ctrl_) {
      std::fprintf(stderr, "on_configure: %s\n", err);
      return CallbackReturn::ERROR;
    }
    mf_controller_sizes(ctrl_.get(), &sizes_);
    // Every buffer the loop uses is sized here, never in update().
    q_.assign(sizes_.n, 0.0);
    qdot_.assign(sizes_.n, 0.0);
    lam_.assign(sizes_.c, 0.0);
    tau_.assign(sizes_.m, 0.0);
    std::printf("configured: n = %zu, m = %zu\n", sizes_.n, sizes_.m);
    return CallbackReturn::SUCCESS;
  }

  CallbackReturn on_activate() {
    mf_controller_reset(ctrl_.get());
    return CallbackReturn::SUCCESS;
  }

  // The real-time update: read the state interfaces, compute, write the
  // command interfaces. A failure leaves the last command in place and the
  // controller's states as they were.
  ReturnType update(double time, double period) {
    int rc = mf_controller_update(ctrl_.get(), time, period, q_.data(), q_.size(), qdot_.data(),
                                  qdot_.size(), lam_.data(), lam_.size(), tau_.data(),
                                  tau_.size());
    if (rc < 0) {
      char msg[256];
      mf_controller_last_error(ctrl_.get(), msg, sizeof msg);
      std::fprintf(stderr, "update: %d: %s\n", rc, msg);
      return ReturnType::ERROR;
    }
    if (rc & MF_DRIFT) ++drift_warnings_;
    return ReturnType::OK;
  }

  // Stand-ins for the state and command interfaces.
  std::vector<double>& q() { return q_; }
  std::vector<double>& qdot() { return qdot_; }
  std::vector<double>& lam() { return lam_; }
  const std::vector<double>& tau() const { return tau_; }
  long drift_warnings() const { return drift_warnings_; }

 private:
  std::unique_ptr<mf_controller, Deleter> ctrl_;
  mf_sizes sizes_{};
  std::vector<double> q_, qdot_, lam_, tau_;
  long drift_warnings_ = 0;
};

std::string read(const char* path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(std::string("cannot read ") + path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CONFIG.toml\n", argv[0]);
    return 2;
  }
  MotionForceController c;
  if (c.on_configure(read(argv[1])) != CallbackReturn::SUCCESS) return 1;
  c.on_activate();
  // The paper's arm on its circle: q2 = pi/2 holds the elbow there, and a
  // toy first-order plant moves q1 under the first torque.
  const double period = 1e-3;
  c.q() = {1.0, 1.5707963267948966};
  long updates = 0;
  for (int k = 0; k < 1000; ++k) {
    double t = k * period;
    c.lam()[0] = 10.0;
    if (c.update(t, period) != ReturnType::OK) return 1;
    ++updates;
    c.qdot()[0] = 1e-3 * c.tau()[0];
    c.q()[0] += period * c.qdot()[0];
  }
  std::printf("updates: %ld, drift warnings: %ld, last tau = [%g, %g]\n", updates,
              c.drift_warnings(), c.tau()[0], c.tau()[1]);
  // every bit of it (C's %a: hexadecimal, exact)
  std::printf("last tau exactly: %a %a\n", c.tau()[0], c.tau()[1]);
  return 0;
}
