#include "tests/fuzz/cli_inputs.hpp"

#include <cxxabi.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <memory>
#include <new>
#include <typeinfo>
#include <vector>

#include "engine/compose.hpp"
#include "engine/error.hpp"
#include "experiments/cli_util.hpp"
#include "experiments/plan_config.hpp"

namespace rnsim::fuzz {
namespace {

std::string demangled(const char* name) {
  int status = 0;
  std::unique_ptr<char, void (*)(void*)> d(abi::__cxa_demangle(name, nullptr, nullptr, &status), std::free);
  return status == 0 && d ? std::string(d.get()) : std::string(name);
}

void loadPlan(const std::string& path, const std::string& scratch_dir) {
  // runPlanCommand with --config PATH (and --out when the file has no out:)
  const GivenValues given = readYamlConfig(path);
  PlanJob job;
  applyPlanValues(job, given);
  if (job.out.empty()) job.out = scratch_dir + "/out.h5";
  if (job.model.empty()) throw InputError("--model: required (or 'model' in the config file)");
  if (job.plan.q0.empty()) throw InputError("--q0: required (or 'q0' in the config file)");
  if (job.plan.qf.empty()) throw InputError("--qf: required (or 'qf' in the config file)");
  const std::string model_where = given.count("model") ? given.at("model").where : "--model";
  cli::checkInputFile(job.model, model_where, "model file");
  std::vector<cli::InputFile> inputs = {{model_where, job.model}, {"--config", path}};
  if (isCompositionFile(job.model))
    for (const std::string& part : cli::compositionSources(job.model)) inputs.push_back({"a URDF", part});
  cli::checkOutputFile(job.out, "--out", inputs, job.force);
  const Model model = loadModelFile(job.model, UrdfOptions{job.locked});
  job.plan.validate(model);
  (void)job.plan.resolvedFor(model);
}

}  // namespace

const char* kindName(InputKind kind) {
  switch (kind) {
    case InputKind::Urdf: return "urdf";
    case InputKind::Compose: return "compose";
    case InputKind::Plan: return "plan";
  }
  return "?";
}

std::optional<InputKind> kindFromName(const std::string& name) {
  for (InputKind k : {InputKind::Urdf, InputKind::Compose, InputKind::Plan})
    if (name == kindName(k)) return k;
  return std::nullopt;
}

void loadLikeCli(InputKind kind, const std::string& path, const std::string& scratch_dir) {
  switch (kind) {
    case InputKind::Urdf:
      (void)loadModelFile(path);
      return;
    case InputKind::Compose:
      // runComposeCommand's inputs, then the model as inspect and plan load it
      (void)cli::compositionSources(path);
      (void)loadModelFile(path);
      return;
    case InputKind::Plan:
      loadPlan(path, scratch_dir);
      return;
  }
}

Outcome judge(InputKind kind, const std::string& path, const std::string& scratch_dir) {
  Outcome o;
  auto finding = [&](const std::string& type, const std::string& message, const std::string& problem) {
    o.category = Outcome::Finding;
    o.type = type;
    o.message = message;
    o.problem = problem;
  };
  try {
    loadLikeCli(kind, path, scratch_dir);
  } catch (const InputError& e) {
    o.category = Outcome::Refused;
    o.type = demangled(typeid(e).name());
    o.message = e.what();
    const bool control = std::any_of(o.message.begin(), o.message.end(), [](char ch) {
      const auto c = static_cast<unsigned char>(ch);
      return (c < 0x20 && c != '\t') || c == 0x7F;
    });
    if (control) finding(o.type, o.message, "the message is not one line (a control character)");
    else if (o.message.empty())
      finding(o.type, o.message, "the message is empty");
  } catch (const NumericalError& e) {
    finding(demangled(typeid(e).name()), e.what(), "bad input reported as a numerical failure (exit 1)");
  } catch (const std::bad_alloc& e) {
    finding(demangled(typeid(e).name()), e.what(), "std::bad_alloc");
  } catch (const std::exception& e) {
    finding(demangled(typeid(e).name()), e.what(), "an exception that is not an rnsim input error");
  } catch (...) {
    const std::type_info* t = abi::__cxa_current_exception_type();
    finding(t ? demangled(t->name()) : "?", "", "an exception that is not a std::exception");
  }
  return o;
}

}  // namespace rnsim::fuzz
