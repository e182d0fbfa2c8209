#include "output.hpp"

#include <charconv>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "ommpc/errors.hpp"
#include "ommpc/io/process.hpp"

namespace ommpc::app {

OutputDir::OutputDir(std::string dir, const std::vector<std::string>& stale)
    : dir_(std::move(dir)) {
  io::ensureDirectory(dir_);
  for (const std::string& s : stale) io::removeStale(path(s));
}

std::string OutputDir::path(const std::string& name) const {
  return dir_ + "/" + name;
}

std::string OutputDir::uniqueName(const std::string& name, const std::string& suffix) {
  return stems_.take(io::safeFileStem(name)) + suffix;
}

std::string OutputDir::write(const std::string& name, const std::string& text) const {
  const std::string p = path(name);
  io::writeFileAtomic(p, text);
  return p;
}

std::string jsonArray(const std::vector<std::string>& objects) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const std::string& o : objects) a.push_back(nlohmann::ordered_json::parse(o));
  return a.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

std::string jsonPretty(const std::string& value) {
  return nlohmann::ordered_json::parse(value).dump(
             2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) +
         "\n";
}

std::string jsonWith(const std::string& object, const std::string& key, const std::string& value) {
  nlohmann::ordered_json o = nlohmann::ordered_json::parse(object);
  o[key] = value;
  return o.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

void runPlotScript(const OutputDir& out, const std::string& scriptName, const char* script,
                   const std::vector<std::string>& args, const std::string& what) {
  const std::string file = out.write(scriptName, script);
  // -I: isolated mode, so that nothing in the output directory or the environment is imported
  std::vector<std::string> argv{"/usr/bin/python3", "-I", std::filesystem::absolute(file).string()};
  for (const std::string& a : args) argv.push_back(std::filesystem::absolute(a).string());
  const int rc = io::runProcess(argv);
  if (rc != 0)
    throw Error("plotting failed for " + what + " (python3 exited with " + std::to_string(rc) +
                "; the figures need /usr/bin/python3 with python3-matplotlib: apt-get install "
                "python3-matplotlib)");
}

}  // namespace ommpc::app
