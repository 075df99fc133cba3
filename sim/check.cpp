#include "sim/check.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace uavsim {

namespace fs = std::filesystem;

namespace {

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&apos;";
        break;
      default:
        // control characters other than tab and newline are not allowed in XML 1.0
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t')
          o += ' ';
        else
          o += c;
    }
  }
  return o;
}

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", s);
  return b;
}

// a word safe to paste into a POSIX shell
std::string shell_quote(const std::string& s) {
  if (!s.empty() &&
      s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                          "_-./=:+,") == std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

CheckCase finish_case(const Scene& scene, const RunOptions& opts, CheckCase c) {
  const auto t0 = std::chrono::steady_clock::now();
  c.loaded = true;
  c.metrics = run_headless(scene, opts);
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!c.metrics.completed && c.metrics.stop_reason == "interrupted") return c;
  c.ran = true;
  c.no_expectations = scene.expect.empty();
  c.rows = check_expectations(scene, c.metrics);
  c.pass = !c.no_expectations && all_pass(c.rows);
  return c;
}

}  // namespace

std::string with_op(const std::string& expected) {
  return expected.find_first_of("<>=") == 0 ? expected : "== " + expected;
}

std::string row_text(const ExpectResult& r) {
  return r.figure + " " + r.measured + " (want " + with_op(r.expected) + ")" +
         (r.where.empty() ? "" : ", " + r.where);
}

std::string failure_text(const CheckCase& c) {
  if (!c.loaded) return c.error;
  if (c.no_expectations) return "no expectations: the scene has no (or an empty) \"expect\" block";
  std::string s;
  for (const auto& r : c.rows) {
    if (r.pass) continue;
    if (!s.empty()) s += '\n';
    s += row_text(r);
  }
  return s;
}

CheckCase check_scene(const Scene& scene, const RunOptions& opts) {
  CheckCase c;
  c.name = scene.name;
  c.file = scene.file;
  c.replay = "uavsim check " + shell_quote(scene.file.string());
  return finish_case(scene, opts, std::move(c));
}

CheckCase check_scene(const fs::path& file, const SceneOverrides& ov, const RunOptions& opts) {
  CheckCase c;
  c.name = file.stem().string();
  c.file = file;
  c.replay = "uavsim check " + shell_quote(file.string());
  try {
    const Scene scene = load_scene(file, ov);
    c.name = scene.name;
    return finish_case(scene, opts, std::move(c));
  } catch (const InputError& e) {
    c.error = e.what();
    return c;
  }
}

std::string junit_xml(std::span<const CheckCase> cases, const std::string& suite) {
  int failures = 0, errors = 0, skipped = 0;
  double total_s = 0;
  for (const CheckCase& c : cases) {
    total_s += c.wall_s;
    if (!c.loaded)
      ++errors;
    else if (!c.ran)
      ++skipped;
    else if (!c.pass)
      ++failures;
  }
  char host[256] = "localhost";
  ::gethostname(host, sizeof host - 1);
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&now, &tm);
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", &tm);
  const std::string counts = " tests=\"" + std::to_string(cases.size()) + "\" failures=\"" +
                             std::to_string(failures) + "\" errors=\"" + std::to_string(errors) +
                             "\" skipped=\"" + std::to_string(skipped) + "\" time=\"" +
                             seconds(total_s) + "\"";
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<testsuites name=\"" + xml_escape(suite) + "\"" + counts + ">\n";
  x += "  <testsuite name=\"" + xml_escape(suite) + "\"" + counts + " timestamp=\"" + stamp +
       "\" hostname=\"" + xml_escape(host) + "\">\n";
  for (const CheckCase& c : cases) {
    x += "    <testcase classname=\"scenes\" name=\"" + xml_escape(c.name) + "\" file=\"" +
         xml_escape(c.file.string()) + "\" time=\"" + seconds(c.wall_s) + "\">\n";
    if (c.ran) {
      // what it measured, so a dashboard can chart it
      x += "      <properties>\n";
      const nlohmann::json m = c.metrics.to_json_summary();
      for (auto it = m.begin(); it != m.end(); ++it)
        x += "        <property name=\"" + xml_escape(it.key()) + "\" value=\"" +
             xml_escape(it.value().is_string() ? it.value().get<std::string>() : it.value().dump()) +
             "\"/>\n";
      x += "      </properties>\n";
    }
    const std::string msg = failure_text(c);
    const auto nl = msg.find('\n');
    const std::string first = xml_escape(nl == std::string::npos ? msg : msg.substr(0, nl) + " ...");
    if (!c.loaded)
      x += "      <error type=\"scene\" message=\"" + first + "\">" + xml_escape(msg) + "</error>\n";
    else if (!c.ran)
      x += "      <skipped message=\"not run (interrupted)\"/>\n";
    else if (!c.pass)
      x += "      <failure type=\"" + std::string(c.no_expectations ? "no-expectations" : "expectation") +
           "\" message=\"" + first + "\">" + xml_escape(msg) + "</failure>\n";
    x += "      <system-out>" + xml_escape("replay: " + c.replay) + "</system-out>\n";
    x += "    </testcase>\n";
  }
  x += "  </testsuite>\n</testsuites>\n";
  return x;
}

}  // namespace uavsim
