// The run files the runner reads back when it resumes: state.json, a checkpoint's journal.json and
// a stage-cache entry's stage.json. Each reader checks the whole file's shape up front, so the
// code that acts on it (run.cpp) meets only the types it expects; a file that is not what the
// runner wrote is an il::Error naming the file, the key and what was expected.
#pragma once
#include <filesystem>

#include <nlohmann/json.hpp>

namespace il::detail {

// state.json: {"stages": {NAME: null | RECORD}, "spec_hash": string, ...} where RECORD is
// {"status": "running" | "done" | "failed", "plugin": string, "outputs": {KEY: string},
// "metrics_mark": MARK, "summary": {...}, ...}; every field but "status" is optional, and a "done"
// record has "outputs". MARK is {"metrics.jsonl": bytes >= 0, "sinks": [...]}. Output paths are
// checked against the run directory where they are used (il::inside_dir).
nlohmann::json read_run_state(const std::filesystem::path& file);

// journal.json of a checkpoint: {"metrics": MARK or null, "summary": {...}}.
nlohmann::json read_checkpoint_journal(const std::filesystem::path& file);

// stage.json of a stage-cache entry: {"outputs": {KEY: NAME}, "summary": {...}, ...} where each
// NAME is a plain file name that exists inside the entry.
nlohmann::json read_cache_entry(const std::filesystem::path& entry_dir);

}  // namespace il::detail
