#include "rpn/reproduce/stage_cache.h"

#include <fmt/format.h>

#include <cstdio>

#include "rpn/base/files.h"
#include "rpn/base/hash.h"
#include "rpn/base/provenance.h"
#include "rpn/base/timer.h"

namespace rpn::reproduce {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path record_of(const fs::path& output) { return fs::path(output.string() + ".stage.json"); }

std::optional<json> read_json(const fs::path& path) {
  auto text = read_file(path);
  if (!text.ok()) return std::nullopt;
  try {
    return json::parse(*text);
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

}  // namespace

void StageCache::log(const std::string& line) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (o_.log) {
    o_.log(line);
  } else {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  }
}

std::string StageCache::tag_of(int index) const { return fmt::format("[{:2d}/{}]", index, total_); }

std::string StageCache::tag() const {
  std::lock_guard<std::mutex> lock(mu_);
  return tag_of(index_);
}

void StageCache::add_result(const StageResult& result) {
  std::lock_guard<std::mutex> lock(mu_);
  stages_.push_back(result);
}

std::string StageCache::rel(const fs::path& p) const {
  return fs::relative(p, o_.out).generic_string();
}

int StageCache::reused() const {
  int n = 0;
  for (const auto& s : stages_) n += s.reused ? 1 : 0;
  return n;
}

fs::path StageCache::pending_of(const fs::path& dir) {
  fs::path d = dir;
  if (!d.has_filename()) d = d.parent_path();  // "runs/x/" -> "runs/x"
  return fs::path(d.string() + ".stage.pending.json");
}

bool StageCache::can_resume(const fs::path& dir, const json& config) const {
  if (o_.force || !fs::is_directory(dir)) return false;
  const auto pending = read_json(pending_of(dir));
  return pending && *pending == config;
}

Status StageCache::mark_pending(const fs::path& dir, const json& config) const {
  return write_file_atomic(pending_of(dir), config.dump(2) + "\n");
}

std::optional<json> StageCache::recorded_config(const fs::path& output) {
  const auto rec = read_json(record_of(output));
  if (!rec || !rec->is_object() || !rec->contains("config")) return std::nullopt;
  return (*rec)["config"];
}

std::optional<json> StageCache::finished_record(const StageSpec& spec) const {
  if (o_.force) return std::nullopt;
  const auto rec = read_json(record_of(spec.output));
  if (!rec || !rec->is_object() || rec->value("config", json()) != spec.config) {
    return std::nullopt;
  }
  const json outs = rec->value("outputs", json::object());
  if (!outs.is_object() || outs.empty()) return std::nullopt;
  for (const auto& [path, sha] : outs.items()) {
    const fs::path p = o_.out / path;
    if (!fs::is_regular_file(p) || !sha.is_string()) return std::nullopt;
    auto actual = sha256_file(p);
    if (!actual.ok() || *actual != sha.get<std::string>()) return std::nullopt;
  }
  return rec;
}

Result<json> StageCache::run(const StageSpec& spec, const std::function<Result<json>()>& work) {
  int index = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    index = ++index_;
  }
  const std::string tag = tag_of(index);
  Stopwatch clock;
  StageResult sr{spec.name, false, 0.0, spec.output};
  // Finished earlier with this config: reuse.
  if (auto rec = finished_record(spec)) {
    sr.reused = true;
    sr.seconds = clock.seconds();
    add_result(sr);
    log(fmt::format("{} {}: reused {} (recorded config matches)", tag, spec.name,
                    rel(spec.output)));
    json info = rec->value("info", json::object());
    info["outputs"] = rec->value("outputs", json::object());
    return info;
  }
  // Run it, hash its outputs, then write the record (and drop a pending marker).
  log(fmt::format("{} {}: running", tag, spec.name));
  std::error_code ec;
  fs::remove(record_of(spec.output), ec);
  auto info = work();
  if (!info.ok()) return Error{fmt::format("{}: {}", spec.name, info.error().message)};
  json outs = json::object();
  for (const auto& p : spec.outputs) {
    auto sha = sha256_file(p);
    if (!sha.ok()) return Error{fmt::format("{}: {}", spec.name, sha.error().message)};
    outs[rel(p)] = *sha;
  }
  sr.seconds = clock.seconds();
  const json rec = {{"stage", spec.name},    {"config", spec.config},
                    {"outputs", outs},       {"info", *info},
                    {"seconds", sr.seconds}, {"provenance", provenance_json(o_.command_line)}};
  RPN_RETURN_IF_ERROR(write_file_atomic(record_of(spec.output), rec.dump(2) + "\n"));
  if (!spec.resumable_dir.empty()) fs::remove(pending_of(spec.resumable_dir), ec);
  add_result(sr);
  log(fmt::format("{} {}: done in {:.1f} s -> {}", tag, spec.name, sr.seconds, rel(spec.output)));
  json out = *info;
  out["outputs"] = outs;
  return out;
}

}  // namespace rpn::reproduce
