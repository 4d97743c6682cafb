// Test helper: a disposable copy of a task folder under the system temp directory.
#pragma once

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

class TaskCopy {
 public:
  TaskCopy(const std::filesystem::path& source, const std::string& label) {
    static std::atomic<int> counter{0};
    dir_ = std::filesystem::temp_directory_path() /
           ("aura_task_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "_" + label);
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    std::filesystem::copy(source, dir_, std::filesystem::copy_options::recursive);
  }
  ~TaskCopy() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  TaskCopy(const TaskCopy&) = delete;
  TaskCopy& operator=(const TaskCopy&) = delete;

  const std::filesystem::path& dir() const { return dir_; }

  nlohmann::json read_json(const std::string& file) const {
    std::ifstream in(dir_ / file);
    return nlohmann::json::parse(in);
  }
  void write(const std::string& file, const std::string& text) const {
    std::filesystem::create_directories((dir_ / file).parent_path());
    std::ofstream(dir_ / file, std::ios::binary) << text;
  }
  void write_json(const std::string& file, const nlohmann::json& value) const { write(file, value.dump(2)); }
  void patch(const std::string& file, const nlohmann::json& operations) const {
    write_json(file, read_json(file).patch(operations));
  }
  void overlay(const std::filesystem::path& folder) const {
    std::filesystem::copy(folder, dir_,
                          std::filesystem::copy_options::recursive | std::filesystem::copy_options::overwrite_existing);
  }
  void remove(const std::string& file) const { std::filesystem::remove(dir_ / file); }

 private:
  std::filesystem::path dir_;
};
