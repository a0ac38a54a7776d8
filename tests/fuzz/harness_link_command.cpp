// The link's Command decoder on the robot's side (hal/linux/link_wire, docs/protocols.md §4.2)
// and the robot's UDP transport behind it (hal/linux/udp_link). Input: records (fuzz_support.h:
// control byte, size, bytes; the CRC fixed up on request; a pause before the tick), each one
// datagram to the robot (RobotRig) followed by one tick. Checks: the decoder's contract
// (checkDecoder), the transport accepting the datagram or counting one drop under the decoder's
// reason, and every tick's outputs: follower torque within ±τmax, wheel speeds within limits,
// every status valid, no allocation.
#define TELELOCO_FUZZ_TELEOP_RIGS
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  teleloco::fuzz::Input in(data, size);
  teleloco::fuzz::RobotRig rig;
  for (int records = 0; records < 16 && !in.empty(); ++records) {
    teleloco::fuzz::feedLink(rig, teleloco::fuzz::readRecord(in));
  }
  return 0;
}
