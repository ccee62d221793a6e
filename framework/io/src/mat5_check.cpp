// The level-5 MAT-file structure check (mat5_check.hpp). Layout from "MAT-File Format", The MathWorks,
// R2023a: section 1 (128-byte header: text, subsystem offset, version 0x0100, endian indicator "MI"),
// table 1-1 (data types), figure 1-7 (small data element format), "miMATRIX format" (array flags,
// dimensions, name, then per class: real/imaginary parts, sparse ir/jc, cells, struct field names and
// fields, object class name) and "miCOMPRESSED" (a zlib stream holding one miMATRIX element).
#include <zlib.h>

#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/io/mat5_check.hpp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>

namespace attitude {
namespace {

// Data types (table 1-1).
enum : std::uint32_t {
  kInt8 = 1,
  kUInt8 = 2,
  kInt16 = 3,
  kUInt16 = 4,
  kInt32 = 5,
  kUInt32 = 6,
  kSingle = 7,
  kDouble = 9,
  kInt64 = 12,
  kUInt64 = 13,
  kMatrix = 14,
  kCompressed = 15,
  kUtf8 = 16,
  kUtf16 = 17,
  kUtf32 = 18
};
// Array classes (table 1-3).
enum : std::uint32_t {
  kCell = 1,
  kStruct = 2,
  kObject = 3,
  kChar = 4,
  kSparse = 5,
  kDoubleClass = 6,
  kUInt64Class = 15,
  kFunction = 16,
  kOpaque = 17
};

// Bytes per element of a data type; 0 for a type that holds no numeric elements.
std::size_t type_size(std::uint32_t t) {
  switch (t) {
    case kInt8:
    case kUInt8:
    case kUtf8:
      return 1;
    case kInt16:
    case kUInt16:
    case kUtf16:
      return 2;
    case kInt32:
    case kUInt32:
    case kSingle:
    case kUtf32:
      return 4;
    case kDouble:
    case kInt64:
    case kUInt64:
      return 8;
    default:
      return 0;
  }
}

// Bytes per element of a numeric class as libmatio holds it in memory.
std::size_t class_size(std::uint32_t c) {
  switch (c) {
    case 6:
    case 14:
    case 15:
      return 8;  // double, int64, uint64
    case 7:
    case 12:
    case 13:
      return 4;  // single, int32, uint32
    case 10:
    case 11:
      return 2;  // int16, uint16
    default:
      return 1;  // char (kept in its stored type), int8, uint8
  }
}

std::uint32_t bswap32(std::uint32_t v) {
  return __builtin_bswap32(v);
}

// A forward-only byte stream: the file itself, or a compressed variable's inflated bytes.
class Stream {
 public:
  virtual ~Stream() = default;
  // false at the end of the stream or on a read error (error() then says which).
  virtual bool read(void *dst, std::size_t n) = 0;
  virtual bool skip(std::uint64_t n) = 0;
  std::uint64_t offset() const { return offset_; }
  const std::string &error() const { return error_; }

 protected:
  std::uint64_t offset_ = 0;
  std::string error_;
};

class FileStream final : public Stream {
 public:
  FileStream(std::FILE *f, std::uint64_t size) : f_(f), size_(size) {}
  std::uint64_t left() const { return size_ - offset_; }
  bool read(void *dst, std::size_t n) override {
    if (n > left()) return false;
    if (std::fread(dst, 1, n, f_) != n) {
      error_ = "read error";
      return false;
    }
    offset_ += n;
    return true;
  }
  bool skip(std::uint64_t n) override {
    if (n > left()) return false;
    if (fseeko(f_, static_cast<off_t>(n), SEEK_CUR) != 0) {
      error_ = "seek error";
      return false;
    }
    offset_ += n;
    return true;
  }

 private:
  std::FILE *f_;
  std::uint64_t size_;
};

// The inflated bytes of the next `in_bytes` bytes of `src` (one zlib stream). Nothing is kept beyond two
// fixed buffers: a bomb costs time in proportion to what it inflates to, never memory.
class InflateStream final : public Stream {
 public:
  InflateStream(FileStream &src, std::uint64_t in_bytes) : src_(src), in_left_(in_bytes) {
    std::memset(&z_, 0, sizeof z_);
    initialised_ = inflateInit(&z_) == Z_OK;
    ok_ = initialised_;
    if (!ok_) error_ = "zlib initialisation failed";
  }
  ~InflateStream() override {
    if (initialised_) inflateEnd(&z_);
  }
  InflateStream(const InflateStream &) = delete;
  InflateStream &operator=(const InflateStream &) = delete;

  bool read(void *dst, std::size_t n) override { return take(static_cast<unsigned char *>(dst), n); }
  bool skip(std::uint64_t n) override { return take(nullptr, n); }

 private:
  bool take(unsigned char *dst, std::uint64_t n) {
    while (n > 0) {
      if (pos_ == len_ && !fill()) return false;
      const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(n, len_ - pos_));
      if (dst) {
        std::memcpy(dst, out_ + pos_, k);
        dst += k;
      }
      pos_ += k;
      offset_ += k;
      n -= k;
    }
    return true;
  }
  bool fill() {
    if (!ok_ || ended_) return false;
    z_.next_out = out_;
    z_.avail_out = sizeof out_;
    while (z_.avail_out == sizeof out_) {
      if (z_.avail_in == 0) {
        if (in_left_ == 0) return false;  // the stream stops before its end: truncated
        const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(sizeof in_, in_left_));
        if (!src_.read(in_, k)) {
          error_ = src_.error().empty() ? "compressed data truncated" : src_.error();
          return false;
        }
        in_left_ -= k;
        z_.next_in = in_;
        z_.avail_in = static_cast<uInt>(k);
      }
      const int r = inflate(&z_, Z_NO_FLUSH);
      if (r == Z_STREAM_END) {
        ended_ = true;
        break;
      }
      if (r != Z_OK && r != Z_BUF_ERROR) {
        error_ = std::string("zlib: ") + (z_.msg ? z_.msg : "corrupt compressed data");
        ok_ = false;
        return false;
      }
    }
    len_ = sizeof out_ - z_.avail_out;
    pos_ = 0;
    return len_ > 0;
  }

  FileStream &src_;
  std::uint64_t in_left_;
  z_stream z_;
  bool initialised_ = false, ok_ = false, ended_ = false;
  unsigned char in_[16384];
  unsigned char out_[65536];
  std::size_t pos_ = 0, len_ = 0;
};

struct Tag {
  std::uint32_t type = 0;
  std::uint32_t nbytes = 0;
  bool small = false;  // small data element: the payload is in `inline_bytes`
  unsigned char inline_bytes[4] = {};
  std::uint64_t padded() const { return small ? 0 : (std::uint64_t{nbytes} + 7) / 8 * 8; }
};

class Checker {
 public:
  Checker(std::string path, const Mat5Limits &limits) : path_(std::move(path)), limits_(limits) {}

  Mat5Summary run() {
    std::unique_ptr<std::FILE, int (*)(std::FILE *)> f(std::fopen(path_.c_str(), "rb"), &std::fclose);
    if (!f) throw Error(path_ + ": cannot open as a MATLAB file (missing or unreadable)");
    if (fseeko(f.get(), 0, SEEK_END) != 0) throw Error(path_ + ": cannot seek (not a regular file?)");
    const off_t size = ftello(f.get());
    if (size < 0 || fseeko(f.get(), 0, SEEK_SET) != 0) throw Error(path_ + ": cannot seek (not a regular file?)");
    FileStream file(f.get(), static_cast<std::uint64_t>(size));
    header(file);
    while (file.left() >= 8) {
      var_.clear();
      const std::uint64_t start = file.offset();
      const Tag t = tag(file);
      if (t.small || t.nbytes > file.left())
        fail(file, "a variable of " + std::to_string(t.nbytes) + " bytes, " + std::to_string(file.left()) +
                       " left in the file (truncated file?)");
      ++summary_.variables;
      if (t.type == kMatrix) {
        matrix(file, t.nbytes, 1);
      } else if (t.type == kCompressed) {
        compressed_ = true;
        {
          InflateStream z(file, t.nbytes);
          const Tag inner = tag(z);
          if (inner.type != kMatrix || inner.small)
            fail(z, "a compressed variable holding data type " + std::to_string(inner.type) + ", expected miMATRIX");
          matrix(z, inner.nbytes, 1);
        }
        compressed_ = false;
        const std::uint64_t used = file.offset() - start - 8;
        if (!file.skip(t.nbytes - used)) fail(file, "cannot skip to the next variable");
      } else if (!file.skip(t.nbytes)) {
        fail(file, "cannot skip a data element of type " + std::to_string(t.type));
      }
    }
    return summary_;
  }

 private:
  [[noreturn]] void fail(const Stream &s, const std::string &what) const {
    std::string where = path_ + ": ";
    if (!var_.empty()) where += "variable '" + var_ + "': ";
    where += compressed_ ? "inflated byte " : "byte ";
    where += std::to_string(s.offset()) + ": ";
    throw Error(where + what + (s.error().empty() ? "" : " (" + s.error() + ")"));
  }

  std::uint32_t word(const unsigned char *p) const {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return swap_ ? bswap32(v) : v;
  }

  void header(FileStream &file) {
    unsigned char h[128];
    const std::string refused = path_ + ": cannot open as a MATLAB file: ";
    if (!file.read(h, sizeof h))
      throw Error(refused + std::to_string(file.left()) + " bytes, shorter than a MAT-file header (128 bytes)");
    // Endian indicator: the characters 'M' 'I' written as one 16-bit value in the writer's byte order.
    const bool host_little = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
    bool file_little;
    if (h[126] == 'I' && h[127] == 'M') {
      file_little = true;
    } else if (h[126] == 'M' && h[127] == 'I') {
      file_little = false;
    } else {
      throw Error(refused +
                  "not a level-5 MAT-file (no endian indicator at byte 126; level-4 files are not "
                  "supported)");
    }
    swap_ = file_little != host_little;
    const unsigned version = file_little ? h[124] | (h[125] << 8) : (h[124] << 8) | h[125];
    if (version == 0x0200)
      throw Error(refused + "a version 7.3 (HDF5) MAT-file, not supported: save it with save(..., '-v7')");
    if (version != 0x0100) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%04x", version);
      throw Error(refused + "MAT-file version " + hex + " in the header, expected 0x0100 (level 5)");
    }
  }

  Tag tag(Stream &s) const {
    unsigned char b[8];
    if (!s.read(b, 8)) fail(s, "a data element's tag is cut off (truncated file?)");
    Tag t;
    const std::uint32_t w0 = word(b);
    if ((w0 >> 16) != 0) {
      t.small = true;
      t.type = w0 & 0xffffu;
      t.nbytes = w0 >> 16;
      if (t.nbytes > 4) fail(s, "a small data element of " + std::to_string(t.nbytes) + " bytes, at most 4");
      std::memcpy(t.inline_bytes, b + 4, 4);
    } else {
      t.type = w0;
      t.nbytes = word(b + 4);
    }
    return t;
  }

  // The next sub-element of a miMATRIX whose remaining content is `left` bytes; its padded payload must fit.
  Tag sub(Stream &s, std::uint64_t &left, const char *what) const {
    if (left < 8) fail(s, std::string("the matrix ends before its ") + what + " (truncated or inconsistent sizes)");
    const Tag t = tag(s);
    left -= 8;
    if (t.padded() > left)
      fail(s, std::string("the ") + what + " declares " + std::to_string(t.nbytes) + " bytes, the matrix holds " +
                  std::to_string(left) + " more");
    return t;
  }

  // A sub-element's payload, copied into `dst` (at most `cap` bytes; the rest skipped).
  void payload(Stream &s, const Tag &t, std::uint64_t &left, unsigned char *dst, std::size_t cap) const {
    if (t.small) {
      std::memcpy(dst, t.inline_bytes, std::min<std::size_t>(cap, 4));
      return;
    }
    const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(cap, t.nbytes));
    if (k && !s.read(dst, k)) fail(s, "a data element is cut off");
    if (!s.skip(t.padded() - k)) fail(s, "a data element is cut off");
    left -= t.padded();
  }
  void skip_payload(Stream &s, const Tag &t, std::uint64_t &left) const {
    if (t.small) return;
    if (!s.skip(t.padded())) fail(s, "a data element is cut off");
    left -= t.padded();
  }

  void account(Stream &s, std::uint64_t elements, std::size_t bytes_each) {
    std::uint64_t bytes = 0;
    if (__builtin_mul_overflow(elements, std::uint64_t{bytes_each}, &bytes) || bytes > limits_.max_matrix_bytes)
      fail(s, std::to_string(elements) + " elements: more than the " + std::to_string(limits_.max_matrix_bytes) +
                  " bytes one matrix may hold");
    summary_.data_bytes += bytes;
    if (summary_.data_bytes > limits_.max_total_bytes)
      fail(s, "the file's matrices hold more than " + std::to_string(limits_.max_total_bytes) + " bytes together");
  }

  // A numeric or char part: `numel` elements must be held by the data element.
  void part(Stream &s, std::uint64_t &left, std::uint64_t numel, std::uint32_t cls, const char *what) {
    if (left == 0 && numel == 0) return;  // an empty matrix may omit its data
    const Tag t = sub(s, left, what);
    const std::size_t ts = type_size(t.type);
    if (ts == 0) fail(s, std::string("the ") + what + " has data type " + std::to_string(t.type) + ", not numeric");
    if (t.nbytes / ts < numel)
      fail(s, std::to_string(numel) + " elements declared, the " + what + " holds " + std::to_string(t.nbytes) +
                  " bytes (damaged file?)");
    account(s, numel, std::max(ts, class_size(cls)));
    skip_payload(s, t, left);
  }

  // `count` nested matrices (cells, or struct fields), each a whole miMATRIX element.
  void nested(Stream &s, std::uint64_t &left, std::uint64_t count, int depth, const char *what) {
    if (count > left / 8)
      fail(s, std::to_string(count) + " " + what + " declared, the matrix holds " + std::to_string(left) +
                  " bytes (at least 8 each; damaged file?)");
    for (std::uint64_t i = 0; i < count; ++i) {
      const Tag t = sub(s, left, what);
      if (t.type != kMatrix || t.small)
        fail(s, std::string("one of the ") + what + " has data type " + std::to_string(t.type) + ", expected miMATRIX");
      matrix(s, t.nbytes, depth + 1);
      left -= t.padded();
      if (!s.skip(t.padded() - t.nbytes)) fail(s, "a matrix's padding is cut off");
    }
  }

  // The content (after the tag) of a miMATRIX element of `len` bytes; consumes exactly `len` bytes.
  void matrix(Stream &s, std::uint64_t len, int depth) {
    if (++summary_.matrices > limits_.max_matrices)
      fail(s, "more than " + std::to_string(limits_.max_matrices) + " matrices (struct fields, cells) in the file");
    if (depth > limits_.max_depth)
      fail(s, "structs and cells nested more than " + std::to_string(limits_.max_depth) + " deep");
    summary_.depth = std::max(summary_.depth, depth);
    std::uint64_t left = len;
    if (left == 0) return;  // an empty matrix ([] in a cell or field)

    // Array flags: class in the low byte, complex 0x0800; nzmax for sparse arrays.
    Tag t = sub(s, left, "array flags");
    if (t.type != kUInt32 || t.nbytes != 8)
      fail(s, "array flags of type " + std::to_string(t.type) + ", expected miUINT32");
    unsigned char flags[8];
    payload(s, t, left, flags, 8);
    const std::uint32_t cls = word(flags) & 0xffu;
    const bool complex = (word(flags) & 0x0800u) != 0;
    const std::uint64_t nzmax = word(flags + 4);

    // Dimensions: at least two non-negative int32.
    t = sub(s, left, "dimensions");
    if (t.type != kInt32 || t.nbytes < 8 || t.nbytes % 4 != 0 || t.nbytes > 4 * 32)
      fail(s, "dimensions of type " + std::to_string(t.type) + " and " + std::to_string(t.nbytes) +
                  " bytes, expected 2 to 32 int32");
    unsigned char dims[4 * 32];
    payload(s, t, left, dims, t.nbytes);
    std::uint64_t numel = 1;
    for (std::uint32_t i = 0; i < t.nbytes / 4; ++i) {
      const auto d = static_cast<std::int32_t>(word(dims + 4 * i));
      if (d < 0) fail(s, "dimension " + std::to_string(i + 1) + " is " + std::to_string(d));
      if (__builtin_mul_overflow(numel, static_cast<std::uint64_t>(d), &numel))
        fail(s, "the dimensions overflow 64 bits");
    }

    // Name (kept for the messages of a top-level variable, up to 63 printable characters).
    t = sub(s, left, "array name");
    if (t.type != kInt8 && t.type != kUInt8 && t.type != kUtf8)
      fail(s, "an array name of type " + std::to_string(t.type) + ", expected miINT8");
    unsigned char name[64];
    const std::size_t n = std::min<std::size_t>(t.nbytes, sizeof name - 1);
    payload(s, t, left, name, n);
    if (depth == 1) {
      var_.clear();
      for (std::size_t i = 0; i < n; ++i) var_.push_back(name[i] >= 32 && name[i] < 127 ? char(name[i]) : '?');
    }

    switch (cls) {
      case kCell:
      case kFunction:
        nested(s, left, numel, depth, "cells");
        break;
      case kObject:
      case kStruct: {
        if (cls == kObject) skip_payload(s, sub(s, left, "class name"), left);
        t = sub(s, left, "field name length");
        if (t.type != kInt32 || t.nbytes != 4) fail(s, "a field name length that is not one int32");
        unsigned char lb[4];
        payload(s, t, left, lb, 4);
        const std::uint32_t name_len = word(lb);
        t = sub(s, left, "field names");
        if (name_len == 0 ? t.nbytes != 0 : (name_len > 4096 || t.nbytes % name_len != 0))
          fail(s, "field names of " + std::to_string(t.nbytes) + " bytes in slots of " + std::to_string(name_len));
        const std::uint64_t nfields = name_len ? t.nbytes / name_len : 0;
        skip_payload(s, t, left);
        std::uint64_t count = 0;
        if (__builtin_mul_overflow(numel, nfields, &count)) fail(s, "elements x fields overflow 64 bits");
        account(s, count, 64);  // libmatio's matvar_t per field value
        nested(s, left, count, depth, "struct fields");
        break;
      }
      case kSparse:
        // ir, jc, real part, imaginary part: sizes checked against the content; libmatio sizes them from
        // their own byte counts, and its data from nzmax.
        account(s, nzmax, 16);
        for (const char *what : {"sparse ir", "sparse jc", "sparse data"}) skip_payload(s, sub(s, left, what), left);
        if (complex) skip_payload(s, sub(s, left, "sparse imaginary data"), left);
        break;
      case kOpaque:
        break;  // not descended into (libmatio does not read it); skipped below
      default:
        if (cls == kChar || (cls >= kDoubleClass && cls <= kUInt64Class)) {
          part(s, left, numel, cls, "real part");
          if (complex) part(s, left, numel, cls, "imaginary part");
        } else {
          fail(s, "unknown MATLAB class " + std::to_string(cls));
        }
    }
    if (!s.skip(left)) fail(s, "the matrix is cut off");
  }

  std::string path_;
  Mat5Limits limits_;
  Mat5Summary summary_;
  bool swap_ = false;
  bool compressed_ = false;
  std::string var_;
};

}  // namespace

Mat5Summary check_mat5_file(const std::string &path, const Mat5Limits &limits) {
  return Checker(path, limits).run();
}

}  // namespace attitude
