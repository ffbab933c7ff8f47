// SPDX-License-Identifier: BSD-3-Clause
// Atomic CSV result files.
#include "apps/cli/csv_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "dlm/error.h"

namespace dlm {
namespace {

[[noreturn]] void Fail(const std::string& what, const std::string& path) {
  std::ostringstream os;
  os << what << " '" << path << "': " << std::strerror(errno);
  throw Error(ReturnCode::kIllInput, os.str());
}

}  // namespace

std::string PngBeside(const std::string& csv_path) {
  return std::filesystem::path(csv_path).replace_extension(".png").string();
}

void MakeOutputDirectory(const std::string& path) {
  std::error_code error;
  std::filesystem::create_directories(path, error);
  if (error) {
    throw Error(ReturnCode::kIllInput,
                "--out: cannot create directory '" + path + "': " + error.message());
  }
}

CsvFile::CsvFile(const std::string& path) : path_(path) {
  if (path_ == "-") {
    char name[] = "/tmp/dlm-stdout-XXXXXX";
    const int fd = mkstemp(name);
    if (fd < 0) Fail("cannot create a temporary file", name);
    temp_path_ = name;
    file_ = fdopen(fd, "w");
  } else {
    temp_path_ = path_ + ".tmp." + std::to_string(getpid());
    file_ = std::fopen(temp_path_.c_str(), "w");
  }
  if (file_ == nullptr) Fail("cannot write", temp_path_);
}

CsvFile::~CsvFile() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_) std::remove(temp_path_.c_str());
}

void CsvFile::WriteHeader(const std::vector<std::string>& columns) {
  for (size_t i = 0; i < columns.size(); ++i) {
    std::fputs(columns[i].c_str(), file_);
    std::fputc(i + 1 < columns.size() ? ',' : '\n', file_);
  }
}

void CsvFile::WriteLine(const std::string& line) {
  std::fputs(line.c_str(), file_);
  std::fputc('\n', file_);
}

void CsvFile::WriteRow(const double* values, int count) {
  for (int i = 0; i < count; ++i) {
    std::fprintf(file_, i + 1 < count ? "%.17g," : "%.17g\n", values[i]);
  }
}

void CsvFile::Commit() {
  const bool write_failed = std::ferror(file_) != 0;
  if (std::fclose(file_) != 0 || write_failed) {
    file_ = nullptr;
    Fail("writing failed for", temp_path_);
  }
  file_ = nullptr;
  if (path_ == "-") {
    std::FILE* in = std::fopen(temp_path_.c_str(), "r");
    if (in == nullptr) Fail("cannot read back", temp_path_);
    char buffer[1 << 16];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, in)) > 0) std::fwrite(buffer, 1, n, stdout);
    std::fclose(in);
    std::fflush(stdout);
    std::remove(temp_path_.c_str());
  } else if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    Fail("cannot move the result into place at", path_);
  }
  committed_ = true;
}

}  // namespace dlm
