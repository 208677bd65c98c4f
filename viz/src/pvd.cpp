#include "mdem/viz/pvd.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "mdem/format.hpp"
#include "mdem/viz/atomic_file.hpp"

namespace mdem::viz {

namespace fs = std::filesystem;

namespace {

std::string xml_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string xml_unescape(std::string_view s, const fs::path& path) {
  std::string out;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (s[k] != '&') {
      out += s[k];
      continue;
    }
    const std::size_t end = s.find(';', k);
    if (end == std::string_view::npos)
      throw std::runtime_error("cannot parse '" + path.string() + "': unterminated '&' in an attribute");
    const std::string_view ent = s.substr(k + 1, end - k - 1);
    if (ent == "amp") out += '&';
    else if (ent == "lt") out += '<';
    else if (ent == "gt") out += '>';
    else if (ent == "quot") out += '"';
    else if (ent == "apos") out += '\'';
    else throw std::runtime_error("cannot parse '" + path.string() + "': unknown entity &" + std::string(ent) + ";");
    k = end;
  }
  return out;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// Attributes of one start tag, the text between the element name and '>' (or '/>').
std::map<std::string, std::string> parse_attributes(std::string_view tag, const fs::path& path) {
  std::map<std::string, std::string> attrs;
  std::size_t k = 0;
  auto fail = [&](const std::string& why) {
    throw std::runtime_error("cannot parse '" + path.string() + "': " + why + " in <" + std::string(tag) + ">");
  };
  while (true) {
    while (k < tag.size() && is_space(tag[k])) ++k;
    if (k >= tag.size() || tag[k] == '/') break;
    const std::size_t name_begin = k;
    while (k < tag.size() && tag[k] != '=' && !is_space(tag[k])) ++k;
    const std::string name(tag.substr(name_begin, k - name_begin));
    while (k < tag.size() && is_space(tag[k])) ++k;
    if (k >= tag.size() || tag[k] != '=') fail("attribute '" + name + "' has no value");
    ++k;
    while (k < tag.size() && is_space(tag[k])) ++k;
    if (k >= tag.size() || (tag[k] != '"' && tag[k] != '\'')) fail("attribute '" + name + "' is not quoted");
    const char quote = tag[k++];
    const std::size_t value_end = tag.find(quote, k);
    if (value_end == std::string_view::npos) fail("attribute '" + name + "' is not closed");
    attrs[name] = xml_unescape(tag.substr(k, value_end - k), path);
    k = value_end + 1;
  }
  return attrs;
}

}  // namespace

PvdCollection::PvdCollection(fs::path path) : path_(std::move(path)) {}

PvdCollection PvdCollection::load(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + path.string() + "' for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.find("<VTKFile") == std::string::npos || text.find("Collection") == std::string::npos)
    throw std::runtime_error("cannot parse '" + path.string() + "': not a VTK collection (.pvd) file");
  if (text.find("</VTKFile>") == std::string::npos)
    throw std::runtime_error("cannot parse '" + path.string() + "': no closing </VTKFile> (truncated?)");

  PvdCollection c(path);
  std::size_t pos = 0;
  while ((pos = text.find("<DataSet", pos)) != std::string::npos) {
    const std::size_t begin = pos + 8;
    const std::size_t end = text.find('>', begin);
    if (end == std::string::npos)
      throw std::runtime_error("cannot parse '" + path.string() + "': unterminated <DataSet");
    const auto attrs = parse_attributes(std::string_view(text).substr(begin, end - begin), path);
    pos = end;
    PvdEntry e;
    const auto t = attrs.find("timestep"), f = attrs.find("file"), p = attrs.find("part");
    if (f == attrs.end() || f->second.empty())
      throw std::runtime_error("cannot parse '" + path.string() + "': a <DataSet> has no file");
    e.file = f->second;
    if (t != attrs.end()) {
      const std::string& s = t->second;
      const auto r = std::from_chars(s.data(), s.data() + s.size(), e.time);
      if (r.ec != std::errc() || r.ptr != s.data() + s.size())
        throw std::runtime_error("cannot parse '" + path.string() + "': timestep \"" + s + "\" of " +
                                 e.file + " is not a number");
    }
    if (p != attrs.end() && !p->second.empty()) {
      const std::string& s = p->second;
      const auto r = std::from_chars(s.data(), s.data() + s.size(), e.part);
      if (r.ec != std::errc() || r.ptr != s.data() + s.size())
        throw std::runtime_error("cannot parse '" + path.string() + "': part \"" + s + "\" of " + e.file +
                                 " is not an integer");
    }
    c.entries_.push_back(std::move(e));
  }
  return c;
}

PvdCollection PvdCollection::open(const fs::path& path) {
  std::error_code ec;
  if (fs::exists(path, ec)) return load(path);
  return PvdCollection(path);
}

void PvdCollection::add(double time, std::string file, int part) {
  if (!std::isfinite(time))
    throw std::invalid_argument("adding '" + file + "' to '" + path_.string() + "': the time is not finite");
  if (file.empty()) throw std::invalid_argument("adding to '" + path_.string() + "': empty file name");
  if (file.find_first_of("\n\r") != std::string::npos)
    throw std::invalid_argument("adding to '" + path_.string() + "': the file name holds a line break");
  PvdCollection next = *this;  // the collection changes only if the file was written
  bool replaced = false;
  for (PvdEntry& e : next.entries_)
    if (e.time == time && e.part == part) {
      e.file = std::move(file);
      replaced = true;
      break;
    }
  if (!replaced) next.entries_.push_back(PvdEntry{time, std::move(file), part});
  next.write();
  entries_ = std::move(next.entries_);
}

void PvdCollection::erase_after(double t) {
  PvdCollection next = *this;
  std::erase_if(next.entries_, [t](const PvdEntry& e) { return e.time > t; });
  next.write();
  entries_ = std::move(next.entries_);
}

std::string PvdCollection::xml() const {
  std::string s =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const PvdEntry& e : entries_)
    s += "    <DataSet timestep=\"" + shortest(e.time) + "\" group=\"\" part=\"" + std::to_string(e.part) +
         "\" file=\"" + xml_escape(e.file) + "\"/>\n";
  s += "  </Collection>\n</VTKFile>\n";
  return s;
}

void PvdCollection::write() const { write_text_atomic(path_, xml()); }

}  // namespace mdem::viz
