// SHA-256 (attitude/core/sha256.hpp) against the test vectors of NIST's "SHA-256" example document (FIPS
// 180-4, Appendix B of its predecessor 180-2): "abc", the 448-bit and 896-bit messages, one million 'a';
// and the empty message. Streamed in pieces of every size, the digest is the same.
#include <attitude/core/error.hpp>
#include <attitude/core/sha256.hpp>
#include <catch2/catch.hpp>
#include <fstream>

#include "support.hpp"

using namespace attitude;

namespace {

const std::string kMillionA(1000000, 'a');
const std::string kMillionADigest = "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0";

}  // namespace

TEST_CASE("sha256: the NIST test vectors", "[sha256]") {
  CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(
      sha256_hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopq"
                 "rstnopqrstu") == "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
  CHECK(sha256_hex(kMillionA) == kMillionADigest);
}

TEST_CASE("sha256: a message streamed in pieces of any size has the digest of the whole", "[sha256]") {
  // Piece sizes around the 64-byte block and the 56-byte padding boundary.
  for (std::size_t piece : {1, 7, 55, 56, 57, 63, 64, 65, 1000, 4096}) {
    Sha256 h;
    for (std::size_t at = 0; at < kMillionA.size(); at += piece)
      h.update(kMillionA.data() + at, std::min(piece, kMillionA.size() - at));
    CHECK(h.hex() == kMillionADigest);
  }
  // Messages of 55, 56 and 64 bytes end in one or two padding blocks: as a whole and byte by byte alike.
  for (std::size_t n : {55, 56, 63, 64, 119, 120}) {
    const std::string m(n, 'x');
    Sha256 h;
    for (char c : m) h.update(&c, 1);
    CHECK(h.hex() == sha256_hex(m));
  }
  const std::array<uint8_t, 32> d = [] {
    Sha256 h;
    h.update("abc", 3);
    return h.digest();
  }();
  CHECK(d[0] == 0xba);
  CHECK(d[31] == 0xad);
}

TEST_CASE("sha256: a file's digest is its bytes'; a missing file is an error naming it", "[sha256]") {
  const std::string dir = test::temp_dir("sha256");
  const std::string path = dir + "/a.bin";
  std::ofstream(path, std::ios::binary) << kMillionA;
  CHECK(sha256_file(path) == kMillionADigest);
  std::ofstream(dir + "/empty", std::ios::binary).close();
  CHECK(sha256_file(dir + "/empty") == sha256_hex(""));
  try {
    sha256_file(dir + "/missing");
    FAIL("no error for a missing file");
  } catch (const Error &e) {
    CHECK(std::string(e.what()) == dir + "/missing: cannot read (No such file or directory)");
  }
}
