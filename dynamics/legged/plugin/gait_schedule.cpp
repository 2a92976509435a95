// The `gait` schedule plugin (the schedule itself: galileo/legged/gait.hpp): the parameters read
// into a GaitRequest, the problem written from it, for a robot model kept between calls.
#include <memory>

#include "centroidal.hpp"
#include "galileo/legged/gait.hpp"

namespace galileo::legged {
namespace {

// Building the robot model was a third of each MPC cycle's schedule (checks, tables, the
// model file's stat): it is kept while the dynamics spec's content is the same.
class GaitSchedule final : public Schedule {
 public:
  Config write(const Config& params) override {
    const Config& dyn_spec = params.at("dynamics");
    if (!dyn_spec.is_map())
      dyn_spec.fail("dynamics: a legged dynamics spec {type: centroidal, ...}");
    if (model_ != nullptr && spec_.same_content(dyn_spec)) {
      dyn_spec.mark_used();  // a spec that passed the check below
    } else {
      model_.reset();
      const std::string dyn_type = dyn_spec.at("type").as_string();
      if (dyn_type != "centroidal" && dyn_type != "single_rigid_body")
        dyn_spec.at("type").fail("the gait schedule needs type: centroidal or single_rigid_body");
      auto model = std::make_unique<const CentroidalModel>(CentroidalModel::from_config(dyn_spec));
      dyn_spec.check_all_used();  // nothing else reads it: a spec kept is a spec checked
      spec_ = dyn_spec.clone();
      model_ = std::move(model);
    }
    return write_gait(read_gait_request(params, *model_), *model_, params.location());
  }

 private:
  Config spec_;
  std::unique_ptr<const CentroidalModel> model_;
};

}  // namespace

std::shared_ptr<Schedule> make_gait_schedule() { return std::make_shared<GaitSchedule>(); }

}  // namespace galileo::legged
