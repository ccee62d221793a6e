// What a plugin file describes (its filters' descriptors), copied out of the plugin into memory the host owns,
// and a byte form of it that crosses a pipe from the scanning child process and lives in the scan cache.
//
// The byte form is read defensively: every length is bounded, a truncated or oversized input is an Error,
// never a crash. Reading does not validate the descriptors; the registry runs validate_filter_desc() on the
// copies (host memory, so validation itself cannot fault).
#pragma once

#include <attitude/plugin.h>

#include <deque>
#include <string>
#include <vector>

namespace attitude {

// Deep copies of filter descriptors with stable addresses (valid as long as this object).
class DescriptorCopies {
 public:
  DescriptorCopies() = default;
  DescriptorCopies(const DescriptorCopies &) = delete;
  DescriptorCopies &operator=(const DescriptorCopies &) = delete;

  // Copies d (which must have passed validate_filter_desc) and returns the copy.
  const att_filter_desc *add(const att_filter_desc &d);
  std::vector<const att_filter_desc *> all() const;

 private:
  struct Param {
    std::string key, unit, description;
    std::vector<double> defaults;
    std::vector<std::string> labels;
    std::vector<const char *> label_ptrs;  // NULL-terminated, into labels
  };
  struct Filter {
    std::string id, name, version, vendor, description;
    std::deque<Param> params;
    std::vector<att_param_desc> table;
    att_filter_desc desc{};
  };
  std::deque<Filter> filters_;
};

// The descriptors as bytes (the interface version first).
std::string serialise_descriptors(uint32_t version, const std::vector<const att_filter_desc *> &filters);
// Reads serialise_descriptors' bytes into `copies`; returns the interface version. Throws Error when the bytes
// are not such a description.
uint32_t deserialise_descriptors(const std::string &bytes, DescriptorCopies &copies);

// Little-endian fixed-width fields and length-prefixed strings, bounded on reading.
class ByteWriter {
 public:
  void u32(uint32_t v);
  void u64(uint64_t v);
  void f64(double v);
  void str(const std::string &s);
  const std::string &bytes() const { return out_; }

 private:
  std::string out_;
};

class ByteReader {
 public:
  explicit ByteReader(const std::string &bytes) : in_(bytes) {}
  uint32_t u32();
  uint64_t u64();
  double f64();
  std::string str(std::size_t max_size = 1 << 20);  // text: no NUL byte
  std::string blob(std::size_t max_size);           // any bytes
  bool at_end() const { return pos_ == in_.size(); }

 private:
  void need(std::size_t n) const;
  const std::string &in_;
  std::size_t pos_ = 0;
};

}  // namespace attitude
