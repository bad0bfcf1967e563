// gen_episodes and eval_vln through their binaries: a run killed with SIGKILL at several moments
// and resumed ends with the metrics of an uninterrupted run, no episode lost or run twice.
#include <gtest/gtest.h>
#include <signal.h>

#include <torch/script.h>

#include <fstream>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/json_io.h"
#include "nav/fixture.h"
#include "data/waypoint_store.h"
#include "model/checkpoint.h"
#include "model/weights.h"
#include "testing/llm_server.h"

namespace smartway::runs {
namespace {
using namespace smartway::nav;
namespace fs = std::filesystem;
using smartway::testing::runCommand;

std::string bin(const std::string& name) { return (smartway::testing::binDir() / name).string(); }

// A random-init depth-only predictor whose weights come from `seed`.
void writeCheckpoint(const fs::path& path, uint64_t seed) {
  const std::string yaml = "rgb_encoder: none\nfusion: depth_only\nrandom_init: true\n";
  const auto cfg = core::Config::fromString(yaml);
  auto m = model::buildSeededModel(model::WaypointModelConfig::fromConfig(cfg.root()), seed);
  model::saveCheckpoint(
      path,
      {yaml, 1, model::stateDict(*m->predictor()), {}, model::encoderWeightsHash(*m), "{}", 0, 0});
}

// A config over the fixture's episodes with a random-init depth-only predictor's candidates
// (slow enough per episode to be killed in the middle).
fs::path writeConfig(const fs::path& dir, const fs::path& scenes_dir = fixture::world().scenes()) {
  const auto& w = fixture::world();
  writeCheckpoint(dir / "model.pt", 0);
  smartway::testing::writeText(
      dir / "eval.yaml", "threads: 1\nworkers: 1\ncheckpoint: " + (dir / "model.pt").string() +
                             "\nepisodes:\n  file: " + (w.dir / "val.json.gz").string() +
                             "\n  gt_file: " + (w.dir / "val_gt.json.gz").string() +
                             "\n  scenes_dir: " + scenes_dir.string() +
                             "\ncamera: {rgb: {width: 32, height: 32}}\nvln: {candidates: "
                             "predicted}\nnavigator: {type: oracle}\n");
  return dir / "eval.yaml";
}

std::vector<std::string> ids(const fs::path& jsonl) {
  std::vector<std::string> out;
  std::ifstream in(jsonl);
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!j.is_discarded()) out.push_back(j.at("episode_id"));  // a torn last line of a killed run
  }
  return out;
}

// --limit, --shard, --episode-ids and --workers are config values: config.yaml records them.
TEST(NavApps, EvalVlnFlagsThatChangeResultsAreInConfigYaml) {
  smartway::testing::TempDir dir;
  const auto config = writeConfig(dir.path());
  smartway::testing::writeText(dir / "ids.txt", fixture::world().episodes.front().id + "\n");
  const auto r =
      runCommand(bin("eval_vln") + " --config " + config.string() +
                 " --set navigator.type=random --limit 1 --shard 0/1" + " --episode-ids " +
                 (dir / "ids.txt").string() + " --workers 1 --out " + (dir / "run").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto recorded = core::Config::fromFile((dir / "run/config.yaml").string());
  const auto e = recorded.root().section("episodes");
  EXPECT_EQ(e.getInt("limit", 0), 1);
  EXPECT_EQ(e.getString("shard", ""), "0/1");
  EXPECT_EQ(e.getString("ids_file", ""), (dir / "ids.txt").string());
  EXPECT_EQ(core::readJson(dir / "run/metrics.json").at("num_episodes"), 1);
}

TEST(NavApps, EvalVlnKilledAndResumedLosesNothing) {
  smartway::testing::TempDir dir;
  const auto config = writeConfig(dir.path());
  const std::string cmd = bin("eval_vln") + " --config " + config.string() + " --out ";
  auto r = runCommand(cmd + (dir / "straight").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path killed = dir / "killed";
  int kills = 0;
  {  // half of the second episode's line is in episodes.jsonl
    ASSERT_EQ(smartway::testing::runToKillPoint(cmd + killed.string(), dir / "log.txt",
                                                "append:episodes.jsonl@2", 120),
              128 + SIGKILL)
        << core::readFile(dir / "log.txt");
    ++kills;
    EXPECT_EQ(ids(killed / "episodes.jsonl").size(), 1u);
  }
  for (int delay_ms : {700, 1300, 2100})
    kills += smartway::testing::killAfter(cmd + killed.string(), dir / "log.txt", delay_ms);
  EXPECT_GE(kills, 2);
  const size_t before =
      fs::exists(killed / "episodes.jsonl") ? ids(killed / "episodes.jsonl").size() : 0;
  EXPECT_LT(before, fixture::world().episodes.size());  // the kills did stop it part-way
  r = runCommand(cmd + killed.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto a = core::readJson(dir / "straight/metrics.json"),
             b = core::readJson(killed / "metrics.json");
  for (const char* key :
       {"TL", "NE", "OSR", "SR", "SPL", "nDTW", "SDTW", "collisions", "num_episodes", "num_failed"})
    EXPECT_EQ(a.at(key), b.at(key)) << key;
  const auto done = ids(killed / "episodes.jsonl");
  EXPECT_EQ(std::set<std::string>(done.begin(), done.end()).size(), done.size());  // none twice
  EXPECT_EQ(done.size(), fixture::world().episodes.size());                        // none lost
}

// A rerun resumes only the experiment its episodes came from (core/result_settings.h): another
// navigator, other weights at the same checkpoint path, or another navmesh beside a scene, is
// refused before anything in the folder changes; more episodes and more workers resume.
TEST(NavApps, EvalVlnResumesOnlyUnderTheSettingsItsEpisodesWereMadeWith) {
  smartway::testing::TempDir dir;
  fs::copy(fixture::world().scenes(), dir / "scenes");
  const auto config = writeConfig(dir.path(), dir / "scenes");
  const fs::path run = dir / "run";
  const std::string cmd = bin("eval_vln") + " --config " + config.string() + " --out " +
                          run.string() + " --set vis_episodes=0";
  auto r = runCommand(cmd + " --limit 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string config_yaml = core::readFile(run / "config.yaml"),
                    episodes = core::readFile(run / "episodes.jsonl");
  r = runCommand(cmd + " --limit 1 --set navigator.type=random");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("navigator.type: oracle -> random"), std::string::npos) << r.output;
  writeCheckpoint(dir / "model.pt", 1);  // retrained into the same file
  r = runCommand(cmd + " --limit 1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("checkpoint: "), std::string::npos) << r.output;
  EXPECT_EQ(core::readFile(run / "config.yaml"), config_yaml);
  EXPECT_EQ(core::readFile(run / "episodes.jsonl"), episodes);
  writeCheckpoint(dir / "model.pt", 0);
  const fs::path navmesh =
      dir / "scenes" / (fixture::world().episodes.front().scene_id + ".navmesh");
  fs::rename(navmesh, dir / "kept.navmesh");  // that scene's navmesh would now be built
  r = runCommand(cmd + " --limit 1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("navmesh of " + fixture::world().episodes.front().scene_id + ": "),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(" -> no file"), std::string::npos) << r.output;
  // A new run folder runs it, saying so before its first episode.
  r = runCommand(bin("eval_vln") + " --config " + config.string() + " --out " +
                 (dir / "built").string() + " --set vis_episodes=0 --limit 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("scenes have no navmesh file beside their mesh and run on one built "
                          "from it, not on habitat's: " +
                          fixture::world().episodes.front().scene_id),
            std::string::npos)
      << r.output;
  fs::rename(dir / "kept.navmesh", navmesh);
  r = runCommand(cmd + " --limit 2 --workers 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto done = ids(run / "episodes.jsonl");
  ASSERT_EQ(done.size(), 2u);
  EXPECT_NE(done[0], done[1]);
  EXPECT_EQ(core::readFile(run / "episodes.jsonl").substr(0, episodes.size()), episodes);
}

TEST(NavApps, EvalVlnOnAFullDiskStopsAndKeepsTheEpisodesItHad) {
  smartway::testing::TempDir dir;
  const auto config = writeConfig(dir.path());
  const std::string cmd = bin("eval_vln") + " --config " + config.string() + " --out ";
  const fs::path run = dir / "run";
  {  // two episodes in episodes.jsonl
    ASSERT_EQ(smartway::testing::runToKillPoint(cmd + run.string(), dir / "log.txt",
                                                "append:episodes.jsonl@3", 120),
              128 + SIGKILL)
        << core::readFile(dir / "log.txt");
  }
  const std::string before = core::readFile(run / "episodes.jsonl");
  const std::string kept = before.substr(0, before.rfind('\n') + 1);  // the two whole lines
  ASSERT_EQ(ids(run / "episodes.jsonl").size(), 2u);
  // The next episode's line cannot fit under the file-size limit.
  const auto limit_kb = (kept.size() + 1023) / 1024;
  auto r = runCommand("bash -c 'ulimit -f " + std::to_string(limit_kb) + "; exec " + cmd +
                      run.string() + "'");  // bash: KiB
  EXPECT_EQ(r.exit_code, 1) << r.output;
  // The first write over the limit is the next episode's trajectory image or its line: the
  // message names the file and the reason.
  EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
  EXPECT_TRUE(r.output.find("cannot append to " + (run / "episodes.jsonl").string()) !=
                  std::string::npos ||
              r.output.find("cannot write " + (run / "vis").string()) != std::string::npos)
      << r.output;
  EXPECT_EQ(core::readFile(run / "episodes.jsonl").substr(0, kept.size()),
            kept);  // the finished episodes intact
  EXPECT_FALSE(fs::exists(run / "metrics.json"));
  r = runCommand(cmd + run.string());  // with room again it finishes, each episode once
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto done = ids(run / "episodes.jsonl");
  EXPECT_EQ(std::set<std::string>(done.begin(), done.end()).size(),
            fixture::world().episodes.size());
  EXPECT_EQ(done.size(), fixture::world().episodes.size());
}

TEST(NavApps, GenEpisodesKilledAndRerunWritesTheSameFiles) {
  smartway::testing::TempDir dir;
  const std::string cmd = bin("gen_episodes") + " --config configs/smoke/gen_episodes.yaml --out ";
  auto r = runCommand(cmd + (dir / "straight").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path killed = dir / "killed";
  // Atomic writes in order: config.yaml, then per house graph, .glb, .json, .navmesh, then the
  // episodes and their ground truth. Killed: the first house's graph landed but not its scene;
  // its .glb but not its navmesh; half of the second house's graph on disk; the episodes
  // written but not their ground truth.
  int kills = 0;
  for (const char* point :
       {"renamed:*@2", "renamed:*@3", "write:*@6", "renamed:val_unseen.json.gz@1"}) {
    EXPECT_EQ(smartway::testing::runToKillPoint(cmd + killed.string(), dir / "log.txt", point, 120),
              128 + SIGKILL)
        << point << "\n"
        << core::readFile(dir / "log.txt");
    ++kills;
    EXPECT_FALSE(fs::exists(killed / "metrics.json")) << point;
  }
  kills += smartway::testing::killAfter(cmd + killed.string(), dir / "log.txt", 400);
  EXPECT_GE(kills, 4);
  r = runCommand(cmd + killed.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  int compared = 0;
  for (const auto& f : fs::recursive_directory_iterator(dir / "straight")) {
    const auto rel = fs::relative(f.path(), dir / "straight");
    if (!f.is_regular_file() || rel == "log.txt" || rel == "metrics.json" || rel == ".lock")
      continue;
    ASSERT_TRUE(fs::exists(killed / rel)) << rel;
    EXPECT_EQ(core::readFile(f.path()), core::readFile(killed / rel)) << rel;  // byte for byte
    ++compared;
  }
  EXPECT_GE(compared, 10);
  EXPECT_EQ(core::readJson(dir / "straight/metrics.json").at("episodes"),
            core::readJson(killed / "metrics.json").at("episodes"));
  for (const auto& f : fs::recursive_directory_iterator(killed))
    EXPECT_EQ(f.path().filename().string().find(".tmp."), std::string::npos) << f.path();
}

TEST(NavApps, GenEpisodesWritesVlnCeFilesAndBadInputExitsTwo) {
  smartway::testing::TempDir dir;
  auto r = runCommand(bin("gen_episodes") + " --config configs/smoke/gen_episodes.yaml --out " +
                      (dir / "eps").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto episodes =
      loadEpisodes(dir / "eps/val_unseen.json.gz", dir / "eps/val_unseen_gt.json.gz");
  EXPECT_GE(episodes.size(), 2u);
  EXPECT_TRUE(fs::exists(dir / ("eps/scenes/" + episodes.front().scene_id + ".graph.json")));
  // The kept houses were built with 1.5 m graph spacing: another spacing is refused, more
  // episodes per house are not.
  r = runCommand(bin("gen_episodes") + " --config configs/smoke/gen_episodes.yaml --out " +
                 (dir / "eps").string() + " --set graph.spacing_m=2");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("graph.spacing_m: 1.5 -> 2"), std::string::npos) << r.output;
  r = runCommand(bin("gen_episodes") + " --config configs/smoke/gen_episodes.yaml --out " +
                 (dir / "eps").string() + " --set episodes.episodes_per_scene=4");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = runCommand(
      bin("eval_vln") +
      " --config configs/smoke/eval_vln.yaml --set episodes.file=/nonexistent.json.gz --out " +
      (dir / "e").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = runCommand(bin("eval_vln") +
                 " --config configs/smoke/eval_vln.yaml --set vln.protcol=vlnce --out " +
                 (dir / "e").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = runCommand(bin("eval_vln") + " --config configs/smoke/eval_vln.yaml --shard 3/2 --out " +
                 (dir / "e").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST(NavApps, NavigateStepPrintsTheActionAndBadInputExits2) {
  smartway::testing::TempDir dir;
  const auto rig = core::CameraRigConfig::fromConfig(
      core::Config::fromFile("configs/camera/turtlebot4_oakd_pro.yaml").root());
  fixture::writeRobotCapture(rig, dir / "pano");
  smartway::testing::LlmTestServer server({smartway::testing::chatReply("Action: A")});
  const std::string cmd = bin("navigate_step") +
                          " --config configs/robot/navigate_step.yaml --set candidates=free_space" +
                          " --set llm.base_url=" + server.baseUrl() + " --set llm.cache=off" +
                          " --state " + (dir / "ep.json").string() +
                          " --instruction 'go to the sofa' --images ";
  auto r = runCommand("env -u OPENAI_API_KEY " + cmd + (dir / "pano").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;  // no key in the environment: a clear error, nothing sent
  EXPECT_NE(r.output.find("OPENAI_API_KEY is not set"), std::string::npos) << r.output;
  EXPECT_EQ(server.requestCount(), 0);
  r = runCommand(cmd + (dir / "pano").string() + " --set \"llm.api_key_env=''\"");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto last = r.output.substr(r.output.rfind("{\"action\""));
  const auto j = nlohmann::json::parse(last.substr(0, last.find('\n')));
  EXPECT_EQ(j.at("action"), "move");
  EXPECT_TRUE(j.contains("rotate_angle_rad"));
  r = runCommand(cmd + (dir / "nowhere").string() + " --set \"llm.api_key_env=''\"");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("rgb_00"), std::string::npos) << r.output;

  // --serve in lockstep, as a robot's node drives it: each reply comes (flushed) before the next
  // request is written, through FIFOs; stdin's end ends the server with exit 0.
  const std::string serve =
      bin("navigate_step") +
      " --config configs/robot/navigate_step.yaml --set candidates=free_space" +
      " --set llm.base_url=" + server.baseUrl() + " --set llm.cache=off --serve";
  const auto request = [&](const std::string& name, const std::string& extra) {
    smartway::testing::writeText(dir / name,
                                 "{\"images\": \"" + (dir / "pano").string() + "\", \"state\": \"" +
                                     (dir / "served.json").string() + "\"" + extra + "}\n");
  };
  request("first.jsonl", ", \"instruction\": \"go to the sofa\"");
  request("next.jsonl", "");
  const std::string d = dir.path().string();
  smartway::testing::writeText(
      dir / "lockstep.sh",
      "set -u\nmkfifo " + d + "/in " + d + "/out\n" + serve + " --set \"llm.api_key_env=''\" < " +
          d + "/in > " + d + "/out &\nexec 3>" + d + "/in 4<" + d + "/out\ncat " + d +
          "/first.jsonl >&3\nIFS= read -r -t 60 a <&4 || exit 3\necho \"R1 $a\"\ncat " + d +
          "/next.jsonl >&3\nIFS= read -r -t 60 b <&4 || exit 4\necho \"R2 $b\"\n"
          "exec 3>&-\nwait $!\necho \"served exit $?\"\n");
  r = runCommand("bash " + (dir / "lockstep.sh").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("R1 {\"action\":\"move\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"step\":1}"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("served exit 0"), std::string::npos) << r.output;
  // No key: refused at the start (exit 2), before a request is read or the LLM asked.
  const int asked = server.requestCount();
  r = runCommand("env -u OPENAI_API_KEY " + serve + " < " + (dir / "next.jsonl").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("OPENAI_API_KEY is not set"), std::string::npos) << r.output;
  EXPECT_EQ(server.requestCount(), asked);
}

// The TurtleBot's 256 x 160 depth through the one input rule (model.input_adapter, recorded in
// the checkpoint) in every command: build_waypoint_data renders it, train_waypoint resizes it
// into its feature cache, eval_waypoint records the same adaptation, the TorchScript export
// takes the camera's own sizes and matches the model, navigate_step runs the checkpoint on the
// robot preset. input_adapter: exact refuses the same data with the sizes named.
TEST(NavApps, OneInputRuleFromDataToTheRobotStep) {
  smartway::testing::TempDir dir;
  const auto root = smartway::testing::projectRoot();
  smartway::testing::writeText(
      dir / "data.yaml",
      "include: " + (root / "configs/data/turtlebot.yaml").string() +
          "\nhouse: {min_rooms: 3, max_rooms: 3}\n"
          "procedural: {train: {count: 1, seed: 1}, val_unseen: {count: 1, seed: 500}}\n"
          "val_seen_fraction: 0.3\ngraph: {max_viewpoints: 6}\nvis_samples: 0\n");
  auto r = runCommand(bin("build_waypoint_data") + " --config " + (dir / "data.yaml").string() +
                      " --out " + (dir / "data").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rig = data::WaypointReader(dir / "data/train.h5").rig();
  EXPECT_EQ(rig.name, "turtlebot4_oakd_pro");
  EXPECT_EQ(rig.depth.height, 160);
  const std::string train =
      bin("train_waypoint") +
      " --config configs/waypoint/turtlebot.yaml --set train.epochs=1 --set train.batch_size=4" +
      " --set train.train_data=" + (dir / "data/train.h5").string() +
      " --set train.val_data=" + (dir / "data/val_seen.h5").string();
  r = runCommand(train + " --set model.input_adapter=exact --out " + (dir / "exact").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("256x160"), std::string::npos) << r.output;
  r = runCommand(train + " --out " + (dir / "train").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto ckpt = dir / "train/checkpoints/best.pt";
  const auto c = model::loadCheckpoint(ckpt);
  EXPECT_EQ(model::modelConfigOf(c).input_adapter, model::InputAdapter::kResize);
  EXPECT_EQ(core::CameraRigConfig::fromJson(c.camera_rig), rig);
  bool resized_cache = false;
  for (const auto& f : fs::directory_iterator(dir / "data/feature_cache"))
    resized_cache |= f.path().filename().string().find(".resized.") != std::string::npos;
  EXPECT_TRUE(resized_cache);
  r = runCommand(bin("eval_waypoint") + " --checkpoint " + ckpt.string() + " --data " +
                 (dir / "data/val_unseen.h5").string() + " --out " + (dir / "eval").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto adapted = core::readJson(dir / "eval/metrics.json").at("camera_rig");
  EXPECT_FALSE(adapted.at("changed").get<bool>());
  EXPECT_TRUE(adapted.at("resized").get<bool>());
  EXPECT_EQ(adapted.at("input_adapter"), "resize");
  const auto recorded =
      core::Config::fromFile((dir / "eval/config.yaml").string());  // the flags are config values
  EXPECT_EQ(recorded.root().getString("checkpoint", ""), ckpt.string());
  EXPECT_EQ(recorded.root().getString("data", ""), (dir / "data/val_unseen.h5").string());
  // The export takes the camera's own sizes; its logits are the model's.
  r = runCommand(bin("export_torchscript") + " --checkpoint " + ckpt.string() +
                 " --with-encoders --out " + (dir / "m.pt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto scripted = torch::jit::load((dir / "m.pt").string());
  torch::manual_seed(5);
  const auto rgb = torch::randint(0, 255, {1, 12, rig.rgb.height, rig.rgb.width, 3}, torch::kUInt8);
  const auto depth = torch::rand({1, 12, rig.depth.height, rig.depth.width});
  const auto model = model::modelFromCheckpoint(c);
  const auto expected = model->predict(model->encode(rgb, depth));
  const auto got = scripted.forward({rgb, depth}).toTensor();
  EXPECT_LT((got - expected).abs().max().item<double>(), 1e-4);
  // navigate_step on the robot preset with this checkpoint.
  fixture::writeRobotCapture(rig, dir / "pano");
  smartway::testing::LlmTestServer server({smartway::testing::chatReply("Action: A")});
  r = runCommand(bin("navigate_step") +
                 " --config configs/robot/navigate_step.yaml --set checkpoint=" + ckpt.string() +
                 " --set llm.base_url=" + server.baseUrl() +
                 " --set llm.cache=off --set \"llm.api_key_env=''\"" + " --state " +
                 (dir / "ep.json").string() + " --instruction 'go to the sofa' --images " +
                 (dir / "pano").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("input_adapter resizes"), std::string::npos) << r.output;
  EXPECT_EQ(server.requestCount(), 1);
  const std::string one_shot = r.output;
  const auto actionLines = [](const std::string& output) {
    std::vector<std::string> lines;
    std::istringstream in(output);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("{\"action\"", 0) == 0 || line.rfind("{\"error\"", 0) == 0)
        lines.push_back(line);
    return lines;
  };
  // --serve: the same checkpoint loaded once for a stream of requests; its first step answers as
  // the one-shot call did, and a malformed request in between costs only its own reply.
  const std::string request = "{\"images\": \"" + (dir / "pano").string() + "\", \"state\": \"" +
                              (dir / "served.json").string() +
                              "\", \"instruction\": \"go to the sofa\"}";
  smartway::testing::writeText(dir / "requests.jsonl", request + "\n[1, 2]\n" + request + "\n");
  r = runCommand(bin("navigate_step") +
                 " --config configs/robot/navigate_step.yaml --set checkpoint=" + ckpt.string() +
                 " --set llm.base_url=" + server.baseUrl() +
                 " --set llm.cache=off --set \"llm.api_key_env=''\" --serve < " +
                 (dir / "requests.jsonl").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto replies = actionLines(r.output);
  ASSERT_EQ(replies.size(), 3u) << r.output;
  EXPECT_EQ(replies[0], actionLines(one_shot).at(0));
  EXPECT_EQ(nlohmann::json::parse(replies[1]).at("exit_code"), 2);
  EXPECT_EQ(nlohmann::json::parse(replies[2]).at("step"), 1);
  EXPECT_EQ(server.requestCount(), 3);
  r = runCommand(bin("navigate_step") + " --config configs/robot/navigate_step.yaml --serve" +
                 " --state " + (dir / "ep.json").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;  // a request's fields are not flags
  r = runCommand(bin("navigate_step") +
                 " --config configs/robot/navigate_step.yaml --set checkpoint=" + ckpt.string() +
                 " --set eval.allow_rig_change=true --state " + (dir / "ep2.json").string() +
                 " --instruction 'go' --images " + (dir / "pano").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;  // the retired flag says where the rule went
  EXPECT_NE(r.output.find("input_adapter"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace smartway::runs
