#include "agglo/io/pvd.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <utility>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"
#include "agglo/io/atomic_file.hpp"

namespace agglo::io {

namespace {

// A small XML reader for the subset a .pvd uses: elements with attributes, comments and the XML
// declaration, no text content. A full XML parser would accept more than a collection can mean;
// this one says precisely, with a line number, where a damaged file stops making sense.
class PvdParser {
 public:
  PvdParser(std::string path, std::string text) : path_(std::move(path)), text_(std::move(text)) {}

  std::vector<PvdEntry> parse() {
    struct Open {
      std::string name;
      int line;
    };
    std::vector<Open> stack;
    bool root_seen = false, collection_seen = false;
    for (;;) {
      skip_space();
      if (at_end()) break;
      const int line = line_;
      if (starts_with("<?")) {
        skip_past("?>", "XML declaration");
      } else if (starts_with("<!--")) {
        skip_past("-->", "comment");
      } else if (starts_with("</")) {
        pos_ += 2;
        const std::string name = read_name();
        skip_space();
        expect('>', fmt::format("</{}", name));
        if (stack.empty() || stack.back().name != name)
          fail(line, stack.empty() ? fmt::format("closing tag </{}> with nothing open", name)
                                   : fmt::format("closing tag </{}> where </{}> (opened at line "
                                                 "{}) was expected",
                                                 name, stack.back().name, stack.back().line));
        stack.pop_back();
      } else if (starts_with("<")) {
        ++pos_;
        const std::string name = read_name();
        bool self_closing = false;
        const auto attributes = read_attributes(name, self_closing);
        element(name, attributes, line, stack.empty() ? "" : stack.back().name, root_seen,
                collection_seen);
        if (!self_closing) stack.push_back({name, line});
      } else {
        fail(line,
             fmt::format("unexpected text '{}' (a collection holds only elements)", snippet()));
      }
    }
    if (!stack.empty())
      fail(line_, fmt::format("end of file inside <{}> opened at line {}", stack.back().name,
                              stack.back().line));
    if (!root_seen) fail(line_, "no <VTKFile> element: not a ParaView collection");
    if (!collection_seen) fail(line_, "no <Collection> element inside <VTKFile>");
    return std::move(entries_);
  }

 private:
  using Attributes = std::map<std::string, std::string>;

  void element(const std::string& name, const Attributes& a, int line, const std::string& parent,
               bool& root_seen, bool& collection_seen) {
    if (parent.empty()) {
      if (root_seen) fail(line, fmt::format("second top-level element <{}>", name));
      if (name != "VTKFile")
        fail(line, fmt::format("top-level element <{}>, expected <VTKFile>", name));
      const auto type = a.find("type");
      if (type == a.end() || type->second != "Collection")
        fail(line, fmt::format("<VTKFile> of type '{}', expected type=\"Collection\"",
                               type == a.end() ? "" : type->second));
      root_seen = true;
    } else if (parent == "VTKFile") {
      if (name != "Collection")
        fail(line, fmt::format("element <{}> inside <VTKFile>, expected <Collection>", name));
      if (collection_seen) fail(line, "second <Collection> element");
      collection_seen = true;
    } else if (parent == "Collection") {
      if (name != "DataSet")
        fail(line, fmt::format("element <{}> inside <Collection>, expected <DataSet>", name));
      entries_.push_back(data_set(a, line));
    } else {
      fail(line, fmt::format("element <{}> inside <{}>: a collection's DataSet holds nothing", name,
                             parent));
    }
  }

  PvdEntry data_set(const Attributes& a, int line) {
    const auto time = a.find("timestep");
    if (time == a.end()) fail(line, "<DataSet> without a timestep attribute");
    const auto file = a.find("file");
    if (file == a.end() || file->second.empty()) fail(line, "<DataSet> without a file attribute");
    const char* begin = time->second.c_str();
    char* end = nullptr;
    errno = 0;
    const double t = std::strtod(begin, &end);
    while (end && (*end == ' ' || *end == '\t'))
      ++end;
    if (end == begin || *end != '\0' || errno == ERANGE || !std::isfinite(t))
      fail(line, fmt::format("timestep '{}' is not a finite number", time->second));
    return {t, file->second};
  }

  Attributes read_attributes(const std::string& element, bool& self_closing) {
    Attributes a;
    for (;;) {
      skip_space();
      if (at_end()) fail(line_, fmt::format("end of file inside the tag <{}", element));
      if (starts_with("/>")) {
        pos_ += 2;
        self_closing = true;
        return a;
      }
      if (text_[pos_] == '>') {
        ++pos_;
        return a;
      }
      const int line = line_;
      const std::string name = read_name();
      skip_space();
      expect('=', fmt::format("attribute {} of <{}>", name, element));
      skip_space();
      if (at_end() || (text_[pos_] != '"' && text_[pos_] != '\''))
        fail(line_, fmt::format("attribute {} of <{}>: value not in quotes", name, element));
      const char quote = text_[pos_++];
      const std::size_t close = text_.find(quote, pos_);
      if (close == std::string::npos)
        fail(line, fmt::format("attribute {} of <{}>: unterminated value", name, element));
      const std::string raw = text_.substr(pos_, close - pos_);
      if (raw.find('<') != std::string::npos)
        fail(line, fmt::format("attribute {} of <{}>: '<' inside a value", name, element));
      advance_to(close + 1);
      if (!a.emplace(name, decode(raw, line)).second)
        fail(line, fmt::format("attribute {} given twice in <{}>", name, element));
    }
  }

  // XML's five named entities and numeric character references (ASCII only: file names and
  // numbers need no more).
  std::string decode(const std::string& raw, int line) const {
    std::string out;
    for (std::size_t k = 0; k < raw.size(); ++k) {
      if (raw[k] != '&') {
        out += raw[k];
        continue;
      }
      const std::size_t semi = raw.find(';', k);
      if (semi == std::string::npos) fail(line, fmt::format("unterminated entity in '{}'", raw));
      const std::string name = raw.substr(k + 1, semi - k - 1);
      static const std::map<std::string, char> named = {
          {"amp", '&'}, {"lt", '<'}, {"gt", '>'}, {"quot", '"'}, {"apos", '\''}};
      if (const auto it = named.find(name); it != named.end()) {
        out += it->second;
      } else if (name.size() > 1 && name[0] == '#') {
        const bool hex = name[1] == 'x';
        const std::string digits = name.substr(hex ? 2 : 1);
        char* end = nullptr;
        const long code = std::strtol(digits.c_str(), &end, hex ? 16 : 10);
        if (digits.empty() || *end != '\0' || code <= 0 || code > 127)
          fail(line, fmt::format("unsupported character reference &{};", name));
        out += static_cast<char>(code);
      } else {
        fail(line, fmt::format("unknown entity &{};", name));
      }
      k = semi;
    }
    return out;
  }

  std::string read_name() {
    const std::size_t start = pos_;
    while (!at_end() &&
           (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_' ||
            text_[pos_] == '-' || text_[pos_] == ':' || text_[pos_] == '.'))
      ++pos_;
    if (pos_ == start)
      fail(line_, fmt::format("expected a name, found '{}'", at_end() ? "end of file" : snippet()));
    return text_.substr(start, pos_ - start);
  }

  void expect(char c, const std::string& where) {
    if (at_end() || text_[pos_] != c)
      fail(line_, fmt::format("expected '{}' after {}, found '{}'", c, where,
                              at_end() ? "end of file" : snippet()));
    ++pos_;
  }

  void skip_past(const char* end, const char* what) {
    const int line = line_;
    const std::size_t at = text_.find(end, pos_);
    if (at == std::string::npos) fail(line, fmt::format("unterminated {}", what));
    advance_to(at + std::strlen(end));
  }

  void advance_to(std::size_t target) {
    for (; pos_ < target; ++pos_)
      if (text_[pos_] == '\n') ++line_;
  }

  void skip_space() {
    while (!at_end() && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  bool at_end() const { return pos_ >= text_.size(); }
  bool starts_with(const char* s) const { return text_.compare(pos_, std::strlen(s), s) == 0; }
  std::string snippet() const {
    std::string s = text_.substr(pos_, 20);
    if (const auto nl = s.find('\n'); nl != std::string::npos) s.resize(nl);
    return s;
  }

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError(fmt::format("{}:{}: {}", path_, line, what));
  }

  std::string path_, text_;
  std::size_t pos_ = 0;
  int line_ = 1;
  std::vector<PvdEntry> entries_;
};

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s)
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  return out;
}

}  // namespace

std::vector<PvdEntry> read_pvd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("{}: read error", path));
  return PvdParser(path, text.str()).parse();
}

void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "  <Collection>\n";
    for (const PvdEntry& e : entries)
      out << fmt::format("    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
                         e.time, escape(e.file));
    out << "  </Collection>\n"
           "</VTKFile>\n";
  });
}

PvdCollection::PvdCollection(std::string path) : path_(std::move(path)) {}

PvdCollection PvdCollection::reopen(std::string path, double keep_until) {
  PvdCollection c(std::move(path));
  if (!std::filesystem::exists(c.path_)) return c;  // a run interrupted before its first frame
  std::vector<PvdEntry> entries = read_pvd(c.path_);
  for (std::size_t k = 1; k < entries.size(); ++k)
    if (!(entries[k].time > entries[k - 1].time))
      throw InputError(
          fmt::format("{}: frame {} ({}) at time {} is not after frame {} at {}: not a collection "
                      "Agglo wrote, cannot resume it",
                      c.path_, k, entries[k].file, entries[k].time, k - 1, entries[k - 1].time));
  for (const PvdEntry& e : entries)
    if (e.time <= keep_until) c.entries_.push_back(e);
  return c;
}

std::size_t PvdCollection::kept_before(double time) const {
  std::size_t n = entries_.size();
  while (n > 0 && entries_[n - 1].time >= time)
    --n;
  return n;
}

void PvdCollection::add(double time, const std::string& file) {
  entries_.resize(kept_before(time));
  entries_.push_back({time, file});
  write_pvd(path_, entries_);
}

void PvdCollection::truncate(std::size_t count) {
  if (count < entries_.size()) entries_.resize(count);
}

}  // namespace agglo::io
