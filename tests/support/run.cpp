#include "support/run.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace test_run {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

Outcome run(const std::string& command, const fs::path& scratch) {
  fs::create_directories(scratch);
  const fs::path out = scratch / ".out", err = scratch / ".err";
  const std::string cmd = "( " + command + " ) >" + quote(out) + " 2>" + quote(err) + " </dev/null";
  const int raw = std::system(cmd.c_str());
  Outcome r;
  r.status = (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

Outcome run_tool(const std::string& program, const std::string& args, const fs::path& scratch, const fs::path& cwd) {
  std::string cmd = std::string(CELLSAT_BIN_DIR) + "/" + program + " " + args;
  if (!cwd.empty()) cmd = "cd " + quote(cwd) + " && " + cmd;
  return run(cmd, scratch);
}

}  // namespace test_run
