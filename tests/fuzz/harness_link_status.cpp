// The link's Status decoder on the station's side (hal/linux/link_wire, docs/protocols.md §4.3)
// and the station's UDP transport behind it (hal/linux/udp_link). Input: one byte choosing the
// operator's interface (bit 0: the leader arm, else the 3D mouse), then records (fuzz_support.h),
// each one datagram to the station (StationRig) followed by one tick. Checks: the decoder's
// contract (checkDecoder), the transport accepting the datagram or counting one drop under the
// decoder's reason, and every tick's outputs: leader torque within ±τmax, every command the
// station sends valid, the base twist within the mouse mapping's maximum, no allocation.
#define TELELOCO_FUZZ_TELEOP_RIGS
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using teleloco::exec::OperatorInterface;
  teleloco::fuzz::Input in(data, size);
  teleloco::fuzz::StationRig rig((in.u8() & 1u) != 0 ? OperatorInterface::kArm : OperatorInterface::kMouse);
  for (int records = 0; records < 16 && !in.empty(); ++records) {
    teleloco::fuzz::feedLink(rig, teleloco::fuzz::readRecord(in));
  }
  return 0;
}
