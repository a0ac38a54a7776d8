#pragma once
/// @file arm_rig.h
/// The arm protocol's test bench: the world's follower arm behind an ArmServer in its own
/// thread, paced at 1 kHz on CLOCK_MONOTONIC (the world's clock in a hardware-in-the-loop run),
/// optionally behind the impairment relay, and a client loop that drives a UdpArm with a
/// gravity-compensated PD hold. Shared by the driver's tests and its benchmark.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <thread>

#include "control/model/data.h"
#include "control/model/model.h"
#include "hal/linux/realtime_clock.h"
#include "hal/linux/udp_arm.h"
#include "sim_hal/devices/arm_server.h"
#include "sim_hal/devices/world_arm_plant.h"
#include "sim_hal/network/udp_impairment_relay.h"
#include "sim_hal/world/world.h"

namespace teleloco::test {

struct ArmRigOptions {
  sim::ArmServerSettings server{};  ///< its ports are made ephemeral
  bool relay = false;               ///< put the relay between the two ends
  sim::RelaySettings relay_settings{};  ///< a_to_b: commands, b_to_a: states; ports are set by the rig
  /// The client's TCP connect and request timeouts; a link that loses packets needs more than
  /// TCP's 1 s SYN retransmission (then 2 s more) to connect every time.
  hal::Nanoseconds client_timeout = hal::kSecond;
};

/// What the server thread publishes every cycle.
struct ArmServerView {
  std::atomic<std::uint8_t> mode{0};
  std::atomic<hal::Nanoseconds> reflex_time{0};  ///< CLOCK_MONOTONIC of the first reflex, 0: none
  std::atomic<std::uint64_t> torque_cycles{0};
  /// The arm's command success rate at its latest torque cycle with a full window (of 100),
  /// written before torque_cycles counts that cycle. Sampled by the client's thread while it
  /// runs: the arm's cycles after the client's last tick go unanswered by design.
  std::atomic<double> success_rate{1.0};
  /// Cycles that came more than 15 ms after the one before: the host stalled the arm itself (a
  /// real arm is hard real-time); the client then rightly sees its link lost.
  std::atomic<std::uint64_t> stalls{0};
};

class ArmRig {
 public:
  ArmRig(const Model& model, const ArmRigOptions& options);
  ~ArmRig();

  /// A client's settings that reach this rig's server (through the relay if there is one).
  hal::UdpArmSettings clientSettings() const;
  /// Tells the relay where the client's states go; call after the client's configure().
  void connectRelay(const hal::UdpArm& arm);

  /// Stops the server thread; afterwards server() may be read from this thread.
  void stopServer();
  /// Stops it and closes its sockets, as an arm that powered off. server() is gone afterwards.
  void closeServer();
  const sim::ArmServer& server() const { return *server_; }
  const ArmServerView& view() const { return view_; }
  sim::UdpImpairmentRelay* relay() { return relay_.get(); }

 private:
  void serve();

  sim::World world_;
  sim::WorldArmPlant plant_;
  std::unique_ptr<sim::ArmServer> server_;
  std::unique_ptr<sim::UdpImpairmentRelay> relay_;
  ArmServerView view_;
  std::atomic<bool> stop_{false};
  hal::Nanoseconds client_timeout_;
  std::thread thread_;
};

/// What a client run saw.
struct ClientRun {
  int ticks = 0;
  int fault_ticks = 0;  ///< ticks whose state carried a fault
  int error_ticks = 0;  ///< ticks whose read() failed
  int backwards = 0;    ///< ticks whose state was older than the one before
  int stalls = 0;       ///< ticks that began over 15 ms after the one before: the host stalled the client
};

/// Drives an active UdpArm: waits for each state, reads it, answers it with
/// g(q) + K (q₀ − q) − D q̇.
class HoldingClient {
 public:
  HoldingClient(const Model& model, hal::UdpArm& arm) : model_(model), arm_(arm) {}
  using OnTick = std::function<bool(const hal::ArmState& state)>;
  /// Runs `ticks` ticks, or fewer if on_tick (which sees every state read) returns false.
  ClientRun run(int ticks, const OnTick& on_tick = nullptr);
  /// One tick without waiting: read, answer. For allocation and cost measurements.
  hal::Status tick(hal::ArmState& state);

 private:
  const Model& model_;
  hal::UdpArm& arm_;
  Data data_;
  bool have_hold_ = false;
  VecN q_hold_ = VecN::Zero();
};

/// A rig with a client brought up against it (through the relay if the options ask for one);
/// throws std::runtime_error with the driver's error if bring-up fails.
struct ActiveArm {
  explicit ActiveArm(const ArmRigOptions& options = {});
  ArmRig rig;
  hal::RealTimeClock clock;
  hal::UdpArm arm;
  HoldingClient client;
};

/// A plant that holds what it is told (q fixed), for tests and benchmarks of the link alone.
class HeldPlant final : public sim::ArmPlant {
 public:
  void sample(hal::JointArray& q, hal::JointArray& dq, hal::JointArray& tau) override {
    q.fill(0.5);
    dq.fill(0.0);
    tau = applied;
  }
  void apply(const hal::JointArray& tau) override { applied = tau; }
  void holdingTorque(const hal::JointArray&, const hal::JointArray&, const hal::JointArray&,
                     hal::JointArray& tau) override {
    tau.fill(1.0);
  }
  hal::JointArray applied{};
};

}  // namespace teleloco::test
