// `teleloco relay --port-a N --target-a N --port-b N --target-b N [...]`: the project's UDP
// impairment relay (sim_hal/network) as a program, in place of netem on a kernel without it.
// Socket A (--address:--port-a) and socket B (--address-b:--port-b): what arrives at A goes out
// of B to --target-address-b:--target-b, what arrives at B goes out of A to --address:--target-a,
// each direction with its own loss, bursts, delay, jitter and duplicates from one seed. Every
// address in 127.0.0.0/8 or 10.0.0.0/8 (the relay's own rule). It runs until SIGINT / SIGTERM
// (or --duration), then prints its counters per direction: one JSON object on stdout, a line a
// direction on stderr.

#include <CLI/CLI.hpp>

#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>

#include "firmware/programs/program_commands.h"
#include "firmware/programs/stop_signal.h"
#include "sim_hal/network/udp_impairment_relay.h"

namespace teleloco::cli {
namespace {

/// One direction as given on the command line: percent and milliseconds.
struct ImpairmentArguments {
  double loss_percent = 0.0;
  double burst_percent = 0.0;
  int burst_length = 1;
  double delay_ms = 0.0;
  double jitter_ms = 0.0;
  double duplicate_percent = 0.0;
};

struct RelayArguments {
  std::string address = "127.0.0.1";
  std::string address_b;
  std::string target_address_b;
  std::uint16_t port_a = 0;
  std::uint16_t port_b = 0;
  std::uint16_t target_a = 0;
  std::uint16_t target_b = 0;
  std::array<ImpairmentArguments, 2> impairments;  ///< by sim::Direction
  std::uint64_t seed = 1;
  double duration = 0.0;  ///< [s]; 0: until SIGINT / SIGTERM
};

/// How the options, the settings and the report name one direction of the relay: the table
/// both directions go through, in this order.
struct DirectionNames {
  sim::Direction direction;
  const char* option_prefix;                     ///< --ab-loss, ...
  const char* phrase;                            ///< in the options' help
  const char* json_key;                          ///< of its counters on stdout
  const char* arrow;                             ///< of its line on stderr
  sim::Impairment sim::RelaySettings::*setting;  ///< its impairment in the relay's settings
};
constexpr std::array<DirectionNames, 2> kDirections = {{
    {sim::Direction::kAToB, "ab", "from A to B", "a_to_b", "A→B", &sim::RelaySettings::a_to_b},
    {sim::Direction::kBToA, "ba", "from B to A", "b_to_a", "B→A", &sim::RelaySettings::b_to_a},
}};

std::size_t indexOf(sim::Direction direction) { return static_cast<std::size_t>(direction); }

hal::Nanoseconds fromMs(double ms) { return static_cast<hal::Nanoseconds>(std::llround(ms * 1e6)); }

sim::Impairment impairment(const ImpairmentArguments& a) {
  sim::Impairment i;
  i.drop_probability = a.loss_percent / 100.0;
  i.burst_probability = a.burst_percent / 100.0;
  i.burst_length = a.burst_length;
  i.delay = fromMs(a.delay_ms);
  i.jitter = fromMs(a.jitter_ms);
  i.duplicate_probability = a.duplicate_percent / 100.0;
  return i;
}

/// "RelaySettings.address_b: why" → "--address-b: why": the relay's message in the options' names.
std::string inOptionNames(const std::string& what) {
  const std::string prefix = "RelaySettings.";
  if (what.rfind(prefix, 0) != 0) return what;
  const std::size_t colon = what.find(':');
  std::string field = what.substr(prefix.size(), colon - prefix.size());
  for (char& c : field) {
    if (c == '_' || c == '.') c = '-';
  }
  return "--" + field + what.substr(colon);
}

nlohmann::json countersJson(const sim::RelayCounters& c) {
  const std::uint64_t accounted =
      c.forwarded + c.dropped_random + c.dropped_burst + c.dropped_injected + c.overflow + c.send_failed;
  return {{"received", c.received},
          {"forwarded", c.forwarded},
          {"dropped_random", c.dropped_random},
          {"dropped_burst", c.dropped_burst},
          {"dropped_injected", c.dropped_injected},
          {"duplicated", c.duplicated},
          {"reordered", c.reordered},
          {"overflow", c.overflow},
          {"send_failed", c.send_failed},
          {"pending_at_stop", c.received - accounted}};
}

void printLine(const char* name, const sim::RelayCounters& c) {
  std::cerr << "teleloco relay: " << name << ": received " << c.received << ", forwarded " << c.forwarded
            << ", lost " << c.dropped_random + c.dropped_burst << " (random " << c.dropped_random << ", in bursts "
            << c.dropped_burst << "), duplicated " << c.duplicated << ", reordered " << c.reordered << ", overflow "
            << c.overflow << ", send failed " << c.send_failed << '\n';
}

int runRelay(const RelayArguments& arguments) {
  sim::RelaySettings settings;
  settings.address = arguments.address;
  settings.address_b = arguments.address_b;
  settings.target_address_b = arguments.target_address_b;
  settings.port_a = arguments.port_a;
  settings.port_b = arguments.port_b;
  settings.target_a = arguments.target_a;
  settings.target_b = arguments.target_b;
  for (const DirectionNames& d : kDirections) {
    settings.*d.setting = impairment(arguments.impairments[indexOf(d.direction)]);
  }
  settings.seed = arguments.seed;
  if (settings.address_b.empty()) settings.address_b = settings.address;
  const std::string target_b_address =
      settings.target_address_b.empty() ? settings.address_b : settings.target_address_b;

  std::unique_ptr<sim::UdpImpairmentRelay> relay;
  try {
    relay = std::make_unique<sim::UdpImpairmentRelay>(settings);
  } catch (const std::invalid_argument& e) {
    std::cerr << "teleloco relay: " << inOptionNames(e.what()) << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "teleloco relay: " << e.what() << '\n';
    return kExitDeviceError;
  }
  programs::installStopSignals();
  relay->start();
  std::cerr << "teleloco relay: A " << settings.address << ':' << relay->portA() << " (→ " << settings.address << ':'
            << settings.target_a << ") ↔ B " << settings.address_b << ':' << relay->portB() << " (→ "
            << target_b_address << ':' << settings.target_b << "), seed " << settings.seed << '\n';

  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  while (!programs::stopRequested() && (arguments.duration <= 0.0 || elapsed() < arguments.duration)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  relay->stop();
  std::array<sim::RelayCounters, 2> counters;  // one snapshot a direction, for both reports
  for (const DirectionNames& d : kDirections) counters[indexOf(d.direction)] = relay->counters(d.direction);
  nlohmann::json j = {{"stalls", relay->stalls()}, {"seconds", elapsed()}, {"seed", settings.seed}};
  for (const DirectionNames& d : kDirections) j[d.json_key] = countersJson(counters[indexOf(d.direction)]);
  std::cout << j.dump(2) << std::endl;
  for (const DirectionNames& d : kDirections) printLine(d.arrow, counters[indexOf(d.direction)]);
  std::cerr << "teleloco relay: stopped" << (programs::stopSignal() ? " by a signal" : "") << " after " << elapsed()
            << " s, " << relay->stalls() << " stalls (passes over "
            << sim::UdpImpairmentRelay::kStallThreshold / hal::kMillisecond << " ms apart)\n";
  return kExitOk;
}

void addImpairmentOptions(CLI::App& app, const DirectionNames& names, ImpairmentArguments& a) {
  const std::string prefix = names.option_prefix;
  const std::string direction = names.phrase;
  app.add_option("--" + prefix + "-loss", a.loss_percent, "[%] 0–100: random loss " + direction)
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--" + prefix + "-burst", a.burst_percent,
                 "[%] 0–100: probability that a datagram " + direction + " starts a burst loss")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--" + prefix + "-burst-length", a.burst_length, "[datagrams] 1–10000: lost per burst " + direction)
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  app.add_option("--" + prefix + "-delay", a.delay_ms, "[ms] 0–10000: fixed one-way delay " + direction)
      ->check(CLI::Range(0.0, 10000.0));
  app.add_option("--" + prefix + "-jitter", a.jitter_ms,
                 "[ms] 0–10000: extra uniform delay in [0, jitter] " + direction + " (reorders)")
      ->check(CLI::Range(0.0, 10000.0));
  app.add_option("--" + prefix + "-duplicate", a.duplicate_percent, "[%] 0–100: datagrams sent twice " + direction)
      ->check(CLI::Range(0.0, 100.0));
}

}  // namespace

Subcommand addRelayCommand(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand(
      "relay", "Relay UDP between two sockets with seeded loss, bursts, delay, jitter and duplicates (no netem)");
  auto arguments = std::make_shared<RelayArguments>();
  RelayArguments& a = *arguments;
  const auto ipv4 = CLI::ValidIPV4;
  app->add_option("--address", a.address,
                  "[IPv4] socket A's address, and where B→A datagrams go (127.0.0.0/8 or 10.0.0.0/8)")
      ->check(ipv4)
      ->capture_default_str();
  app->add_option("--port-a", a.port_a, "[UDP port] socket A's; side A's program sends here")
      ->required()
      ->check(CLI::Range(1, 65535));
  app->add_option("--target-a", a.target_a, "[UDP port] side A's program, at --address: B→A datagrams go there")
      ->required()
      ->check(CLI::Range(1, 65535));
  app->add_option("--address-b", a.address_b, "[IPv4] socket B's address (default: --address)")->check(ipv4);
  app->add_option("--port-b", a.port_b, "[UDP port] socket B's; side B's program sends here")
      ->required()
      ->check(CLI::Range(1, 65535));
  app->add_option("--target-address-b", a.target_address_b,
                  "[IPv4] side B's program: A→B datagrams go there (default: --address-b)")
      ->check(ipv4);
  app->add_option("--target-b", a.target_b, "[UDP port] side B's program's port")
      ->required()
      ->check(CLI::Range(1, 65535));
  for (const DirectionNames& d : kDirections) {
    addImpairmentOptions(*app, d, a.impairments[indexOf(d.direction)]);
  }
  app->add_option("--seed", a.seed, "the impairments' seed (the same seed, the same decisions)")->capture_default_str();
  app->add_option("--duration", a.duration, "[s] stop after this long; 0: at SIGINT / SIGTERM")
      ->check(CLI::Range(0.0, 1e7))
      ->capture_default_str();
  return {app, [arguments] { return runRelay(*arguments); }};
}

}  // namespace teleloco::cli
