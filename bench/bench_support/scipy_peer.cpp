// SPDX-License-Identifier: GPL-3.0-or-later
#include "bench_support/scipy_peer.h"

#include <fstream>
#include <iostream>
#include <stdexcept>

#include "bench_support/peer.h"

namespace workspan::bench {

void write_f64(const std::filesystem::path& path, const Eigen::MatrixX3d& P) {
  const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> R = P;
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(R.data()),
          static_cast<std::streamsize>(R.size() * sizeof(double)));
  if (!f) throw std::runtime_error("cannot write " + path.string());
}

std::string ScipyPeer::add(nlohmann::json task) {
  std::string id = "t";
  id += std::to_string(tasks.size());  // not "t" + ...: GCC 12 -Wrestrict false positive
  task["id"] = id;
  tasks.push_back(std::move(task));
  return id;
}

void ScipyPeer::run(double timeout) {
  if (!available || tasks.empty()) return;
  nlohmann::json job;
  job["tasks"] = tasks;
  const std::filesystem::path job_path = dir / "scipy-job.json",
                              result_path = dir / "scipy-result.json";
  std::ofstream(job_path) << job.dump();
  PeerOptions o;
  o.timeout = timeout;
  const PeerResult r =
      run_peer({kPython, WORKSPAN_SCIPY_PEER, job_path.string(), result_path.string()}, o);
  std::cerr << r.out;  // it writes its results to result_path; anything else it says, here
  if (!r.ok()) {
    available = false;
    note = "scipy peer failed (" + r.error + "); its columns are empty";
    return;
  }
  try {
    std::ifstream f(result_path);
    info = nlohmann::json::parse(f);
    for (const auto& res : info["results"]) results[res["id"].get<std::string>()] = res;
  } catch (const std::exception& e) {
    available = false;
    note =
        std::string("scipy peer's result was not read (") + e.what() + "); its columns are empty";
  }
}

std::optional<nlohmann::json> ScipyPeer::result(const std::string& id) const {
  const auto it = results.find(id);
  if (it == results.end()) return std::nullopt;
  return it->second;
}

}  // namespace workspan::bench
