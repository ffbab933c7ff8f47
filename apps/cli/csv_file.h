// SPDX-License-Identifier: BSD-3-Clause
// A CSV result file written whole or not at all: rows go to a temporary file beside the target,
// which is renamed onto the target by Commit(); a file that is never committed (a failed run)
// is removed. The target "-" means standard output, copied there on Commit().
#ifndef DLM_APPS_CLI_CSV_FILE_H_
#define DLM_APPS_CLI_CSV_FILE_H_

#include <cstdio>
#include <string>
#include <vector>

namespace dlm {

// Creates `path` and its parents (std::filesystem::create_directories); throws Error(kIllInput)
// naming the flag --out and the path when that fails.
void MakeOutputDirectory(const std::string& path);

// The plot beside a result file: "dir/name.csv" → "dir/name.png" (the last extension of the
// file name replaced, or ".png" appended when it has none).
std::string PngBeside(const std::string& csv_path);

class CsvFile {
 public:
  // Opens the temporary file; throws Error(kIllInput) naming the path when it cannot.
  explicit CsvFile(const std::string& path);
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;

  void WriteHeader(const std::vector<std::string>& columns);
  // One row of numbers, each printed with %.17g (round-trip exact).
  void WriteRow(const double* values, int count);
  void WriteRow(const std::vector<double>& values) {
    WriteRow(values.data(), static_cast<int>(values.size()));
  }
  // One line of text, as it is (a newline is added).
  void WriteLine(const std::string& line);
  // Moves the finished file into place; throws Error(kIllInput) when that fails.
  void Commit();

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string temp_path_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

}  // namespace dlm

#endif  // DLM_APPS_CLI_CSV_FILE_H_
