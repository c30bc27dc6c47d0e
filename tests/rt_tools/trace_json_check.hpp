#pragma once
// A strict JSON parser (RFC 8259: no trailing commas, no comments, escapes and numbers as the grammar says) and a
// schema check of Chrome Trace Event JSON (the Trace Event Format document: JSON Object Format with a
// traceEvents array), for the export tests. Independent of the exporter's code.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace agi::trace::test {

struct JsonValue {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject } type{Type::kNull};
  bool boolean{false};
  double number{0.0};
  std::string text;  // string value, or the number's literal text
  std::vector<JsonValue> array;
  std::vector<std::pair<std::string, JsonValue>> object;

  const JsonValue* get(const std::string& key) const {
    for (const auto& [k, v] : object) {
      if (k == key) return &v;
    }
    return nullptr;
  }
  /// The value under key; throws std::runtime_error when absent (tests).
  const JsonValue& at(const std::string& key) const {
    const JsonValue* v = get(key);
    if (v == nullptr) throw std::runtime_error("no key '" + key + "'");
    return *v;
  }
};

class JsonParser {
 public:
  explicit JsonParser(const std::string& text) : s_(text) {}
  /// The document; throws std::runtime_error("byte N: ...") on the first error.
  JsonValue parse() {
    ws();
    JsonValue v = value(0);
    ws();
    if (i_ != s_.size()) fail("expected the end of the document");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("byte " + std::to_string(i_) + ": " + what);
  }
  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t')) ++i_;
  }
  bool eat(char c) {
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  JsonValue value(int depth) {
    if (depth > 64) fail("nesting deeper than 64");
    if (i_ >= s_.size()) fail("expected a value, got the end");
    JsonValue v;
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      v.type = JsonValue::Type::kObject;
      ws();
      if (eat('}')) return v;
      while (true) {
        ws();
        if (i_ >= s_.size() || s_[i_] != '"') fail("expected a key string");
        std::string key = string();
        ws();
        if (!eat(':')) fail("expected ':'");
        ws();
        v.object.emplace_back(std::move(key), value(depth + 1));
        ws();
        if (eat(',')) continue;
        if (eat('}')) return v;
        fail("expected ',' or '}'");
      }
    }
    if (c == '[') {
      ++i_;
      v.type = JsonValue::Type::kArray;
      ws();
      if (eat(']')) return v;
      while (true) {
        ws();
        v.array.push_back(value(depth + 1));
        ws();
        if (eat(',')) continue;
        if (eat(']')) return v;
        fail("expected ',' or ']'");
      }
    }
    if (c == '"') {
      v.type = JsonValue::Type::kString;
      v.text = string();
      return v;
    }
    if (s_.compare(i_, 4, "true") == 0) {
      i_ += 4;
      v.type = JsonValue::Type::kBool;
      v.boolean = true;
      return v;
    }
    if (s_.compare(i_, 5, "false") == 0) {
      i_ += 5;
      v.type = JsonValue::Type::kBool;
      return v;
    }
    if (s_.compare(i_, 4, "null") == 0) {
      i_ += 4;
      return v;
    }
    return number();
  }
  std::string string() {
    ++i_;  // '"'
    std::string out;
    while (true) {
      if (i_ >= s_.size()) fail("unterminated string");
      const char c = s_[i_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (i_ >= s_.size()) fail("unterminated escape");
      const char e = s_[i_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          if (i_ + 4 > s_.size()) fail("short \\u escape");
          for (int k = 0; k < 4; ++k) {
            if (!std::isxdigit(static_cast<unsigned char>(s_[i_ + k]))) fail("bad \\u escape");
          }
          const unsigned cp = static_cast<unsigned>(std::strtoul(s_.substr(i_, 4).c_str(), nullptr, 16));
          i_ += 4;
          out += cp < 0x80 ? static_cast<char>(cp) : '?';
          break;
        }
        default: fail("bad escape");
      }
    }
  }
  JsonValue number() {
    const std::size_t start = i_;
    eat('-');
    if (i_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[i_]))) fail("expected a value");
    if (s_[i_] == '0') {
      ++i_;
    } else {
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    if (eat('.')) {
      if (i_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[i_]))) fail("expected a digit after '.'");
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      ++i_;
      if (!eat('+')) eat('-');
      if (i_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[i_]))) fail("bad exponent");
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    JsonValue v;
    v.type = JsonValue::Type::kNumber;
    v.text = s_.substr(start, i_ - start);
    v.number = std::strtod(v.text.c_str(), nullptr);
    return v;
  }

  const std::string& s_;
  std::size_t i_{0};
};

struct ChromeCheck {
  std::vector<std::string> problems;  ///< empty: the document passes
  std::map<std::string, std::size_t> count_by_ph;
  std::size_t flows_started{0};
  std::size_t flows_finished{0};
};

/// Checks the Trace Event Format rules the viewers rely on: required fields per ph; ts and dur numbers, dur >= 0;
/// per (pid, tid), ts non-decreasing in file order over X/B/E/i events, B/E pairs nest, X events nest (a slice
/// either contains the next or ends before it starts); M events name a process or thread; every flow start "s" has
/// exactly one finish "f" with the same (cat, name, id) at or after it, steps "t" lie between them.
inline ChromeCheck checkChromeTrace(const JsonValue& root) {
  ChromeCheck c;
  const auto problem = [&c](std::size_t index, const std::string& what) {
    if (c.problems.size() < 30) c.problems.push_back("event " + std::to_string(index) + ": " + what);
  };
  if (root.type != JsonValue::Type::kObject) {
    c.problems.push_back("the document is not an object");
    return c;
  }
  const JsonValue* events = root.get("traceEvents");
  if (events == nullptr || events->type != JsonValue::Type::kArray) {
    c.problems.push_back("no traceEvents array");
    return c;
  }
  constexpr double kEps = 1e-6;  // us; every ts/dur has at most 3 decimals
  struct Track {
    double last_ts{-1e300};
    std::vector<double> x_ends;  // open X slices, innermost last
    std::vector<std::string> b_names;
  };
  std::map<std::pair<double, double>, Track> tracks;
  struct Flow {
    int starts{0};
    int finishes{0};
    double s_ts{0}, f_ts{0};
    std::vector<double> steps;
  };
  std::map<std::tuple<std::string, std::string, std::string>, Flow> flows;
  const std::set<std::string> known_ph = {"X", "B", "E", "i", "I", "M", "s", "t", "f", "C"};
  for (std::size_t n = 0; n < events->array.size(); ++n) {
    const JsonValue& e = events->array[n];
    if (e.type != JsonValue::Type::kObject) {
      problem(n, "not an object");
      continue;
    }
    const JsonValue* ph = e.get("ph");
    if (ph == nullptr || ph->type != JsonValue::Type::kString || known_ph.count(ph->text) == 0) {
      problem(n, "missing or unknown ph");
      continue;
    }
    ++c.count_by_ph[ph->text];
    const auto num = [&](const char* key) -> const JsonValue* {
      const JsonValue* v = e.get(key);
      return v != nullptr && v->type == JsonValue::Type::kNumber ? v : nullptr;
    };
    const auto str = [&](const char* key) -> const JsonValue* {
      const JsonValue* v = e.get(key);
      return v != nullptr && v->type == JsonValue::Type::kString ? v : nullptr;
    };
    const JsonValue* pid = num("pid");
    const JsonValue* tid = num("tid");
    if (pid == nullptr || tid == nullptr) {
      problem(n, "pid and tid must be numbers");
      continue;
    }
    const std::string& p = ph->text;
    if (p == "M") {
      const JsonValue* name = str("name");
      const JsonValue* args = e.get("args");
      if (name == nullptr || args == nullptr || args->type != JsonValue::Type::kObject) {
        problem(n, "M needs name and args");
      } else if (name->text == "process_name" || name->text == "thread_name") {
        const JsonValue* v = args->get("name");
        if (v == nullptr || v->type != JsonValue::Type::kString) problem(n, "M " + name->text + " needs args.name");
      } else if (name->text == "process_sort_index" || name->text == "thread_sort_index") {
        const JsonValue* v = args->get("sort_index");
        if (v == nullptr || v->type != JsonValue::Type::kNumber) problem(n, "M sort index needs args.sort_index");
      } else {
        problem(n, "unknown M event " + name->text);
      }
      continue;
    }
    const JsonValue* ts = num("ts");
    if (ts == nullptr) {
      problem(n, "ts must be a number");
      continue;
    }
    if (p == "s" || p == "t" || p == "f") {
      const JsonValue* name = str("name");
      const JsonValue* cat = str("cat");
      const JsonValue* id = e.get("id");
      if (name == nullptr || cat == nullptr || id == nullptr ||
          (id->type != JsonValue::Type::kNumber && id->type != JsonValue::Type::kString)) {
        problem(n, "flow events need name, cat and id");
        continue;
      }
      Flow& f = flows[{cat->text, name->text, id->text}];
      if (p == "s") {
        ++f.starts;
        f.s_ts = ts->number;
      } else if (p == "f") {
        ++f.finishes;
        f.f_ts = ts->number;
        if (f.starts == 0) problem(n, "flow finish before its start (file order)");
      } else {
        f.steps.push_back(ts->number);
        if (f.starts == 0) problem(n, "flow step before its start (file order)");
      }
      continue;
    }
    if (p == "X" || p == "B" || p == "i" || p == "I") {
      if (str("name") == nullptr) {
        problem(n, p + " needs a name");
        continue;
      }
    }
    if (p == "i" || p == "I") {
      if (const JsonValue* sc = e.get("s")) {
        if (sc->type != JsonValue::Type::kString || (sc->text != "t" && sc->text != "p" && sc->text != "g")) {
          problem(n, "instant scope must be t, p or g");
        }
      }
    }
    Track& tr = tracks[{pid->number, tid->number}];
    if (ts->number + kEps < tr.last_ts) {
      problem(n, "ts " + ts->text + " goes back on its thread (previous " + std::to_string(tr.last_ts) + ")");
    }
    tr.last_ts = std::max(tr.last_ts, ts->number);
    // Slices that ended at or before this event's start are closed.
    while (!tr.x_ends.empty() && tr.x_ends.back() <= ts->number + kEps) tr.x_ends.pop_back();
    if (p == "X") {
      const JsonValue* dur = num("dur");
      if (dur == nullptr || dur->number < 0) {
        problem(n, "X needs dur >= 0");
        continue;
      }
      const double end = ts->number + dur->number;
      if (!tr.x_ends.empty() && end > tr.x_ends.back() + kEps) {
        problem(n, "X slice [" + ts->text + ", +" + dur->text + "] overlaps its parent, which ends at " +
                       std::to_string(tr.x_ends.back()));
      }
      if (dur->number > kEps) tr.x_ends.push_back(end);
    } else if (p == "B") {
      tr.b_names.push_back(e.at("name").text);
    } else if (p == "E") {
      if (tr.b_names.empty()) {
        problem(n, "E without B");
      } else {
        const JsonValue* name = str("name");
        if (name != nullptr && name->text != tr.b_names.back()) problem(n, "E closes '" + tr.b_names.back() + "'");
        tr.b_names.pop_back();
      }
    }
  }
  for (const auto& [key, tr] : tracks) {
    if (!tr.b_names.empty()) c.problems.push_back("a B without E on a track");
  }
  for (const auto& [key, f] : flows) {
    c.flows_started += static_cast<std::size_t>(f.starts);
    c.flows_finished += static_cast<std::size_t>(f.finishes);
    const std::string name = std::get<0>(key) + "/" + std::get<1>(key) + "/" + std::get<2>(key);
    if (f.starts != 1 || f.finishes != 1) {
      if (c.problems.size() < 30) {
        c.problems.push_back("flow " + name + ": " + std::to_string(f.starts) + " starts, " +
                             std::to_string(f.finishes) + " finishes (expected one each)");
      }
      continue;
    }
    if (f.f_ts + kEps < f.s_ts) c.problems.push_back("flow " + name + " finishes before it starts");
    for (const double t : f.steps) {
      if (t + kEps < f.s_ts || t > f.f_ts + kEps) c.problems.push_back("flow " + name + ": a step outside it");
    }
  }
  return c;
}

}  // namespace agi::trace::test
