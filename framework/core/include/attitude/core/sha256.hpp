// SHA-256 (FIPS 180-4, section 6.2): the hash run.json records of its graph, its plugins and its inputs.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace attitude {

// Streaming SHA-256: update() with the message in pieces of any size, then hex() once.
class Sha256 {
 public:
  Sha256();
  void update(const void *data, std::size_t n);
  // The digest as 64 lowercase hex digits. Ends the message: update() must not be called after it.
  std::string hex();
  // The digest as 32 bytes (ends the message, as hex()).
  std::array<uint8_t, 32> digest();

 private:
  void block(const uint8_t *p);
  std::array<uint32_t, 8> h_;
  std::array<uint8_t, 64> buf_{};
  std::size_t used_ = 0;  // bytes in buf_
  uint64_t length_ = 0;   // message length in bytes
};

// SHA-256 of a text, 64 lowercase hex digits.
std::string sha256_hex(const std::string &text);

// SHA-256 of a file's bytes, read in blocks; throws Error "<path>: cannot read (<why>)".
std::string sha256_file(const std::string &path);

}  // namespace attitude
