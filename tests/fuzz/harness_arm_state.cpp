// The arm protocol's decoders on the controller's side (hal/linux/arm_wire, docs/protocols.md §1):
// the State of the arm's 1 kHz stream, and the ConnectReply and Reply of its TCP requests.
// Input: records (fuzz_support.h: control byte, size, bytes; the CRC fixed up on request), each
// decoded as all three. Checks: one verdict per decoder, the output untouched on a drop, an
// accepted message re-encoding to its bytes, finite and in-range values, the TCP reader's header
// check agreeing with the whole frame's, no allocation. Each accepted state becomes the follower's
// next state in the robot (RobotRig), which then ticks once under a live manipulation command:
// follower torque within ±τmax, wheel speeds within limits, every status valid.
#define TELELOCO_FUZZ_TELEOP_RIGS
#include "tests/fuzz/fuzz_support.h"

#include <optional>

#include "hal/linux/arm_wire.h"

namespace {

using namespace teleloco;
namespace aw = armwire;

auto decode = [](auto in, auto& out) { return aw::decode(in, out); };
auto encode = [](const auto& message, auto out) { return aw::encode(message, out); };

bool finiteJoints(const hal::JointArray& a) { return fuzz::allFinite(a); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  std::optional<fuzz::RobotRig> rig;  // brought up at the first accepted state
  std::uint64_t command_id = 1;
  for (int records = 0; records < 16 && !in.empty(); ++records) {
    const fuzz::Record r = fuzz::readRecord(in);
    const std::span<const std::uint8_t> bytes = r.datagram.view();

    aw::ConnectReplyMessage connect_reply;
    fuzz::checkArmHeader(bytes, aw::Kind::kConnectReply, false, fuzz::checkDecoder(bytes, connect_reply, decode, encode));
    aw::ReplyMessage reply;
    fuzz::checkArmHeader(bytes, aw::Kind::kReply, false, fuzz::checkDecoder(bytes, reply, decode, encode));

    aw::StateMessage state;
    if (fuzz::checkDecoder(bytes, state, decode, encode) != aw::DropReason::kNone) continue;
    FUZZ_CHECK(finiteJoints(state.q) && finiteJoints(state.dq) && finiteJoints(state.tau_measured) &&
                   finiteJoints(state.tau_applied),
               "an accepted state's joint values are finite");
    FUZZ_CHECK(state.success_rate >= 0.0f && state.success_rate <= 1.0f, "its success rate is in [0, 1]");
    FUZZ_CHECK(static_cast<std::uint8_t>(state.mode) <= 2 && (state.errors & ~aw::kKnownErrors) == 0,
               "its mode and error bits are known");

    if (!rig) rig.emplace();
    hal::ArmState& next = rig->followerState();
    next.q = state.q;
    next.dq = state.dq;
    next.tau_measured = state.tau_measured;
    rig->sendCommand(command_id++);
    rig->tick(r.pause_ms);
  }
  return 0;
}
