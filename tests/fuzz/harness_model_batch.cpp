// `teleloco model --batch` (firmware/model_command, its number lists: firmware/number_list), run
// in-process as main runs it, the input as its standard input, the Panda as its model. Checks,
// line by line against the command's help: blank and '#' lines are skipped; a line that is not
// 14 finite numbers (parseNumbers) is reported on stderr with its number and the reason, and
// skipped; every other line gets one stdout line, in order, a JSON object whose q is the line's
// first seven numbers exactly and whose pose, Jacobian, gravity, inertia, manipulability and its
// gradient are numbers (they depend on q only, which is finite); the exit code is 1 exactly when
// a line was rejected.
#include "tests/fuzz/fuzz_support.h"

#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "firmware/offline/model_command.h"
#include "firmware/offline/number_list.h"

namespace {

using namespace teleloco;

/// Standard input, output and error on strings while it lives.
class Redirect {
 public:
  explicit Redirect(const std::string& in) : in_(in) {
    std::cin.clear();
    cin_ = std::cin.rdbuf(in_.rdbuf());
    cout_ = std::cout.rdbuf(out_.rdbuf());
    cerr_ = std::cerr.rdbuf(err_.rdbuf());
  }
  ~Redirect() {
    std::cin.rdbuf(cin_);
    std::cout.rdbuf(cout_);
    std::cerr.rdbuf(cerr_);
    std::cin.clear();
  }
  std::string out() const { return out_.str(); }
  std::string err() const { return err_.str(); }

 private:
  std::istringstream in_;
  std::ostringstream out_, err_;
  std::streambuf* cin_ = nullptr;
  std::streambuf* cout_ = nullptr;
  std::streambuf* cerr_ = nullptr;
};

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

bool skipped(const std::string& line) {
  const auto first = std::find_if(line.begin(), line.end(), [](char c) { return !cli::isListSpace(c); });
  return first == line.end() || *first == '#';
}

void checkAnswer(const std::string& answer, const std::vector<double>& values) {
  const nlohmann::json object = nlohmann::json::parse(answer, nullptr, false);
  FUZZ_CHECK(object.is_object(), "each answer is a JSON object");
  FUZZ_CHECK(object["q"].is_array() && object["q"].size() == 7, "its q has seven numbers");
  for (std::size_t i = 0; i < 7; ++i) {
    FUZZ_CHECK(object["q"][i].is_number() && object["q"][i].get<double>() == values[i], "q is the line's, exactly");
  }
  for (const char* key : {"T", "J", "g", "H", "grad_m"}) {
    FUZZ_CHECK(object[key].is_array(), "the q-only quantities are present");
    for (const auto& row : object[key]) {
      if (row.is_array()) {
        for (const auto& x : row) FUZZ_CHECK(x.is_number(), "the q-only quantities are finite numbers");
      } else {
        FUZZ_CHECK(row.is_number(), "the q-only quantities are finite numbers");
      }
    }
  }
  FUZZ_CHECK(object["m"].is_number(), "the manipulability is a finite number");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input = fuzz::text(data, size);
  CLI::App app("teleloco");
  const cli::Subcommand model = cli::addModelCommand(app);
  const std::string urdf = fuzz::sourcePath("models/panda/panda.urdf");
  const std::vector<const char*> argv{"teleloco", "model", "--batch", "--urdf", urdf.c_str()};
  app.parse(static_cast<int>(argv.size()), argv.data());
  int code = 0;
  std::string out, err;
  {
    const Redirect redirect(input);
    code = model.run();
    out = redirect.out();
    err = redirect.err();
  }
  const std::vector<std::string> answers = lines(out);
  std::size_t answered = 0, rejected = 0, number = 0;
  std::vector<double> values;
  for (const std::string& line : lines(input)) {
    ++number;
    if (skipped(line)) continue;
    if (const std::optional<std::string> error = cli::parseNumbers(line, 14, values)) {
      ++rejected;
      const std::string report = "line " + std::to_string(number) + ": " + *error;
      FUZZ_CHECK(err.find(report) != std::string::npos, "a rejected line is reported with its number and reason");
      continue;
    }
    FUZZ_CHECK(answered < answers.size(), "every accepted line is answered");
    checkAnswer(answers[answered++], values);
  }
  FUZZ_CHECK(answered == answers.size(), "one answer per accepted line, no more");
  FUZZ_CHECK(code == (rejected != 0 ? 1 : 0), "the exit code is 1 exactly when a line was rejected");
  return 0;
}
