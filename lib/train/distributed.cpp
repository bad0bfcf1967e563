#include "train/distributed.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <torch/torch.h>

#include <filesystem>

#include "core/errors.h"

extern char** environ;

namespace smartway::train {

struct Distributed::Impl {
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
};

Distributed::Distributed(int rank, int world, const std::string& url) : rank_(rank), world_(world) {
  if (world < 1 || rank < 0 || rank >= world)
    throw core::InputError("distributed: rank " + std::to_string(rank) + " is not in [0, " +
                           std::to_string(world) + ")");
  c10::intrusive_ptr<c10d::Store> store;
  if (url.rfind("file://", 0) == 0) {
    store = c10::make_intrusive<c10d::FileStore>(url.substr(7), world);
  } else if (url.rfind("tcp://", 0) == 0) {
    const std::string hostport = url.substr(6);
    const auto colon = hostport.rfind(':');
    if (colon == std::string::npos)
      throw core::InputError("distributed: --store tcp://HOST:PORT, got " + url);
    c10d::TCPStoreOptions opts;
    opts.port = static_cast<uint16_t>(std::stoi(hostport.substr(colon + 1)));
    opts.isServer = rank == 0;
    opts.numWorkers = world;
    store = c10::make_intrusive<c10d::TCPStore>(hostport.substr(0, colon), opts);
  } else {
    throw core::InputError("distributed: --store must be file:///path or tcp://host:port, got '" +
                           url + "'");
  }
  auto options = c10d::ProcessGroupGloo::Options::create();
  options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
  impl_ = std::make_shared<Impl>();
  impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(store, rank, world, options);
}

Distributed::~Distributed() = default;

void Distributed::allreduceSum(const std::vector<torch::Tensor>& tensors) const {
  if (!active() || tensors.empty()) return;
  std::vector<torch::Tensor> flat;
  for (const auto& t : tensors) flat.push_back(t.reshape({-1}));
  auto buffer = torch::cat(flat);
  std::vector<torch::Tensor> io{buffer};
  impl_->group->allreduce(io)->wait();
  int64_t at = 0;
  for (const auto& t : tensors) {
    t.copy_(buffer.slice(0, at, at + t.numel()).view_as(t));
    at += t.numel();
  }
}

void Distributed::barrier() const {
  if (active()) impl_->group->barrier()->wait();
}

int launchLocalWorkers(int argc, char** argv, int world, const std::string& store_path) {
  std::filesystem::remove(store_path);
  std::vector<pid_t> children;
  for (int rank = 0; rank < world; ++rank) {
    std::vector<std::string> args;
    for (int i = 0; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--nproc") {
        ++i;  // drop its value
        continue;
      }
      if (a.rfind("--nproc=", 0) == 0) continue;
      args.push_back(a);
    }
    for (const std::string& extra :
         {std::string("--rank"), std::to_string(rank), std::string("--world"),
          std::to_string(world), std::string("--store"), "file://" + store_path})
      args.push_back(extra);
    if (rank > 0) args.push_back("--log-level=warn");  // one voice on the console
    std::vector<char*> cargv;
    for (auto& a : args) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, cargv.data(), environ) != 0)
      throw std::runtime_error("cannot start worker " + std::to_string(rank));
    children.push_back(pid);
  }
  int worst = 0;
  for (pid_t pid : children) {
    int status = 0;
    waitpid(pid, &status, 0);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 1;
    if (code == 2 || (code != 0 && worst == 0)) worst = code;
  }
  std::filesystem::remove(store_path);
  return worst;
}

}  // namespace smartway::train
