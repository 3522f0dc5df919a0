#pragma once
// The output folder of a run: a run never mixes its files with another run's. A folder that
// holds a run log is another run's (or this one's, to resume); it is refused unless the caller
// asks for it to be cleaned, which removes the files tangle writes there (and nothing else).
#include <string>

namespace tangle {

enum class OutputFolder {
  Fresh,   ///< refuse a folder that holds another run's outputs
  Clean,   ///< remove the outputs of a previous run first
  Resume,  ///< continue the run whose outputs are there
};

/// Creates the folder or checks and prepares an existing one as asked. Throws InputError
/// naming the folder and what to do (choose another, --clean, --resume).
void prepare_output_folder(const std::string& path, OutputFolder mode);

/// Whether a file name is one a run writes (logs, scenes, tables, plots, snapshots, states).
bool is_run_output(const std::string& file_name);

}  // namespace tangle
