// The arm protocol's decoders on the arm's side (hal/linux/arm_wire, docs/protocols.md §1), as
// the arm server (sim_hal/devices/arm_server) runs them: the Command datagram answering each
// state, and the Connect and Request of the TCP connection. Input: records (fuzz_support.h), each
// decoded as all three. Checks: one verdict per decoder, the output untouched on a drop, an
// accepted message re-encoding to its bytes, an accepted command's torques finite and its flags
// known, the TCP reader's header check agreeing with the whole frame's, no allocation.
#include "tests/fuzz/fuzz_support.h"

#include <cmath>

#include "hal/linux/arm_wire.h"

namespace {

using namespace teleloco;
namespace aw = armwire;

auto decode = [](auto in, auto& out) { return aw::decode(in, out); };
auto encode = [](const auto& message, auto out) { return aw::encode(message, out); };

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  for (int records = 0; records < 16 && !in.empty(); ++records) {
    const fuzz::Record r = fuzz::readRecord(in);
    const std::span<const std::uint8_t> bytes = r.datagram.view();

    aw::ConnectMessage connect;
    fuzz::checkArmHeader(bytes, aw::Kind::kConnect, true, fuzz::checkDecoder(bytes, connect, decode, encode));
    aw::RequestMessage request;
    fuzz::checkArmHeader(bytes, aw::Kind::kRequest, false, fuzz::checkDecoder(bytes, request, decode, encode));

    aw::CommandMessage command;
    if (fuzz::checkDecoder(bytes, command, decode, encode) == aw::DropReason::kNone) {
      for (const double tau : command.tau) FUZZ_CHECK(std::isfinite(tau), "an accepted command's torques are finite");
      FUZZ_CHECK((command.flags & ~aw::kFlagFinished) == 0, "its flags are known");
    }
  }
  return 0;
}
