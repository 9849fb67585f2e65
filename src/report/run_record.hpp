#pragma once
// What `efference run` keeps beside a job's metrics.csv: job.toml (the efference version, the
// libraries linked in, the config hash, then the job's canonical configuration) and
// stages.csv (the wall seconds of each stage, rows added by every call). The report of
// `efference compare` reads both; a folder holding only metrics.csv has neither.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace efference::report {

inline constexpr const char* kJobFile = "job.toml";
inline constexpr const char* kStagesFile = "stages.csv";
// A sweep's OUT/sweep.csv (experiment/sweep.hpp writes it, compare reads it): one row a
// variant under this header.
inline constexpr const char* kSweepFile = "sweep.csv";
inline constexpr const char* kSweepHeader =
    "variant,kind,parent,config_hash,training_hash,settings";

// One stage of one call: "generate" (a dataset, "what" its name, 0 s when it was reused),
// "train" (the training steps, the test-set evaluation or the detection, summed over the
// runs this call trained) or "analyse".
struct StageTime {
  std::string stage, what;
  double seconds = 0;
};

// The text of job.toml: its comment header (version, libraries, config hash, the job's seed,
// which the canonical configuration leaves out when it is the default), then the canonical
// configuration.
std::string job_record_text(const std::string& config_hash, std::uint64_t seed,
                            const std::string& canonical);

std::string stages_csv(const std::vector<StageTime>& rows);
// InputError naming the file and line when a row is not stage,what,seconds.
std::vector<StageTime> read_stages_csv(const std::filesystem::path& file);
// Adds `rows` to `file` (created with its header when missing), rewritten atomically. One
// writer per file: a call that trains a slice of the runs keeps its own file
// (stages_file_name).
void append_stage_times(const std::filesystem::path& file, const std::vector<StageTime>& rows);
// "stages.csv", or "stages-runs-A-B.csv" for a call that trains the runs A..B-1 only.
std::string stages_file_name(int first_run, int last_run, bool slice);

// A job folder as the report shows it; fields are empty when the folder does not record them.
struct JobRecord {
  bool has_job = false, has_stages = false;
  std::string version, libraries, config_hash, seed;
  std::vector<StageTime> stages;  // every stages*.csv of the folder, in file-name order
};
JobRecord read_job_record(const std::filesystem::path& dir);

}  // namespace efference::report
