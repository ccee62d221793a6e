#include <attitude/core/error.hpp>
#include <attitude/hosting/plugin_description.hpp>
#include <cstring>

namespace attitude {

const att_filter_desc *DescriptorCopies::add(const att_filter_desc &d) {
  Filter &f = filters_.emplace_back();
  f.id = d.id;
  f.name = d.name;
  f.version = d.version;
  f.vendor = d.vendor;
  f.description = d.description;
  for (uint32_t i = 0; i < d.param_count; ++i) {
    const att_param_desc &p = d.params[i];
    Param &c = f.params.emplace_back();
    c.key = p.key;
    c.unit = p.unit;
    c.description = p.description;
    c.defaults.assign(p.default_value, p.default_value + p.count);
    if (p.enum_labels)
      for (std::size_t k = 0; p.enum_labels[k]; ++k) c.labels.emplace_back(p.enum_labels[k]);
    for (const auto &l : c.labels) c.label_ptrs.push_back(l.c_str());
    c.label_ptrs.push_back(nullptr);
    att_param_desc t = p;
    t.key = c.key.c_str();
    t.unit = c.unit.c_str();
    t.description = c.description.c_str();
    t.default_value = c.defaults.data();
    t.enum_labels = p.enum_labels ? c.label_ptrs.data() : nullptr;
    f.table.push_back(t);
  }
  f.desc = d;
  f.desc.size = sizeof(att_filter_desc);
  f.desc.id = f.id.c_str();
  f.desc.name = f.name.c_str();
  f.desc.version = f.version.c_str();
  f.desc.vendor = f.vendor.c_str();
  f.desc.description = f.description.c_str();
  f.desc.params = f.table.empty() ? nullptr : f.table.data();
  return &f.desc;
}

std::vector<const att_filter_desc *> DescriptorCopies::all() const {
  std::vector<const att_filter_desc *> out;
  for (const auto &f : filters_) out.push_back(&f.desc);
  return out;
}

void ByteWriter::u32(uint32_t v) {
  for (int i = 0; i < 4; ++i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void ByteWriter::u64(uint64_t v) {
  for (int i = 0; i < 8; ++i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void ByteWriter::f64(double v) {
  uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  u64(bits);
}
void ByteWriter::str(const std::string &s) {
  u32(static_cast<uint32_t>(s.size()));
  out_ += s;
}

void ByteReader::need(std::size_t n) const {
  if (in_.size() - pos_ < n) throw Error("truncated (" + std::to_string(in_.size()) + " bytes)");
}
uint32_t ByteReader::u32() {
  need(4);
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<unsigned char>(in_[pos_ + i])) << (8 * i);
  pos_ += 4;
  return v;
}
uint64_t ByteReader::u64() {
  need(8);
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(static_cast<unsigned char>(in_[pos_ + i])) << (8 * i);
  pos_ += 8;
  return v;
}
double ByteReader::f64() {
  const uint64_t bits = u64();
  double v = 0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}
std::string ByteReader::str(std::size_t max_size) {
  std::string s = blob(max_size);
  if (s.find('\0') != std::string::npos) throw Error("a string with a NUL byte");
  return s;
}
std::string ByteReader::blob(std::size_t max_size) {
  const uint32_t n = u32();
  if (n > max_size)
    throw Error("a string of " + std::to_string(n) + " bytes (at most " + std::to_string(max_size) + ")");
  need(n);
  std::string s = in_.substr(pos_, n);
  pos_ += n;
  return s;
}

std::string serialise_descriptors(uint32_t version, const std::vector<const att_filter_desc *> &filters) {
  ByteWriter w;
  w.u32(version);
  w.u32(static_cast<uint32_t>(filters.size()));
  for (const att_filter_desc *d : filters) {
    w.str(d->id);
    w.str(d->name);
    w.str(d->version);
    w.str(d->vendor);
    w.str(d->description);
    w.u64(d->capabilities);
    w.u32(d->param_count);
    for (uint32_t i = 0; i < d->param_count; ++i) {
      const att_param_desc &p = d->params[i];
      w.u32(p.id);
      w.u32(p.type);
      w.u32(p.flags);
      w.u32(p.count);
      w.str(p.key);
      w.str(p.unit);
      w.str(p.description);
      w.f64(p.min_value);
      w.f64(p.max_value);
      for (uint32_t k = 0; k < p.count; ++k) w.f64(p.default_value[k]);
      uint32_t labels = 0;
      if (p.enum_labels)
        while (p.enum_labels[labels]) ++labels;
      w.u32(p.enum_labels ? labels + 1 : 0);  // 0: no label table; else the labels and the NULL
      for (uint32_t k = 0; k < labels; ++k) w.str(p.enum_labels[k]);
    }
  }
  return w.bytes();
}

uint32_t deserialise_descriptors(const std::string &bytes, DescriptorCopies &copies) {
  ByteReader r(bytes);
  const uint32_t version = r.u32();
  const uint32_t n = r.u32();
  if (n > 4096) throw Error(std::to_string(n) + " filters (at most 4096)");
  for (uint32_t f = 0; f < n; ++f) {
    // Plain host-side storage for the strings while the table is built; add() copies them again.
    std::string id = r.str(128), name = r.str(256), version_text = r.str(64), vendor = r.str(256),
                description = r.str(4096);
    att_filter_desc d{};
    d.size = sizeof d;
    d.id = id.c_str();
    d.name = name.c_str();
    d.version = version_text.c_str();
    d.vendor = vendor.c_str();
    d.description = description.c_str();
    d.capabilities = r.u64();
    d.param_count = r.u32();
    if (d.param_count > 1024) throw Error("param_count " + std::to_string(d.param_count) + " (at most 1024)");
    std::deque<std::string> text;
    std::deque<std::vector<double>> defaults;
    std::deque<std::vector<const char *>> labels;
    std::vector<att_param_desc> params(d.param_count);
    for (auto &p : params) {
      p.id = r.u32();
      p.type = r.u32();
      p.flags = r.u32();
      p.count = r.u32();
      if (p.count > 64) throw Error("a parameter count of " + std::to_string(p.count) + " (at most 64)");
      p.key = text.emplace_back(r.str(64)).c_str();
      p.unit = text.emplace_back(r.str(64)).c_str();
      p.description = text.emplace_back(r.str(4096)).c_str();
      p.min_value = r.f64();
      p.max_value = r.f64();
      auto &def = defaults.emplace_back(p.count);
      for (auto &v : def) v = r.f64();
      p.default_value = def.data();
      const uint32_t nl = r.u32();
      if (nl > 256) throw Error(std::to_string(nl) + " enum labels (at most 255)");
      if (nl == 0) {
        p.enum_labels = nullptr;
      } else {
        auto &ptrs = labels.emplace_back();
        for (uint32_t k = 0; k + 1 < nl; ++k) ptrs.push_back(text.emplace_back(r.str(64)).c_str());
        ptrs.push_back(nullptr);
        p.enum_labels = ptrs.data();
      }
    }
    d.params = params.empty() ? nullptr : params.data();
    copies.add(d);
  }
  if (!r.at_end()) throw Error("bytes after the last filter");
  return version;
}

}  // namespace attitude
