// Fuzz target: whole Android and iOS recording folders (read_phone_recording, framework/smartphone/src/readers.cpp,
// which picks read_android_recording or read_ios_recording from the folder's contents). One input holds
// several files, each introduced by a line "%%file NAME" (NAME: letters, digits, '.', '-', '_'; any
// letter case, as the reader matches names ignoring case); text before the first such line is ignored.
// The folder (one per process) is emptied before each input, so absent files are exercised too.
// Seeds: corpus/phone_recording/ (the tyrex recordings' files trimmed to a few lines; corpus/README.md).
#include "fuzz_support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/smartphone/readers.hpp>

#include <filesystem>

namespace {

bool plain_name(const std::string &n) {
  if (n.empty() || n.size() > 64 || n == "." || n == "..") return false;
  for (char c : n)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '_'))
      return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
  namespace fs = std::filesystem;
  static const std::string folder = attitude_fuzz::temp_dir().file("Thibaud_Phone_NoDist_Texting");
  std::error_code ec;
  fs::remove_all(folder, ec);
  fs::create_directory(folder, ec);
  if (ec) std::abort();
  const std::vector<std::string> parts = attitude_fuzz::split(attitude_fuzz::as_string(data, size), "%%file ");
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::size_t nl = parts[i].find('\n');
    const std::string name = parts[i].substr(0, nl);
    if (!plain_name(name)) continue;
    attitude_fuzz::write_file(folder + "/" + name, nl == std::string::npos ? std::string() : parts[i].substr(nl + 1));
  }
  try {
    const attitude::PhoneRecording r = attitude::read_phone_recording(folder);
    (void)r;
  } catch (const attitude::Error &) {
  }
  return 0;
}
