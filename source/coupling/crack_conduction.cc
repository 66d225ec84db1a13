#include <fdem/coupling/crack_conduction.h>

#include <numeric>

namespace fdem
{
  CrackConduction::CrackConduction(const Parameters::Coupling &coupling,
                                   HeatSolver                 &heat_solver)
    : prm(coupling)
    , heat(heat_solver)
  {
    heat.enable_splitting();
  }

  void
  CrackConduction::update(const FDEMModel &model, ContactSolver &contact)
  {
    unsigned int n_broken = 0;
    for (const auto s : model.joint_state)
      n_broken += s != FailureMode::intact;
    if (n_broken != broken_seen)
      {
        broken_seen = n_broken;
        broken.clear();
        // the corners (mechanical nodes 4 t + v) that intact joints tie
        const std::vector<std::uint32_t> &root = contact.bonds_now(model);
        for (unsigned int j = 0; j < model.n_joints; ++j)
          if (model.joint_state[j] != FailureMode::intact)
            broken.push_back(j);
        // the largest conductance each link can take, for the stable step
        std::vector<CrackLink> bound;
        bound.reserve(3 * broken.size());
        for (const auto j : broken)
          for (unsigned int k = 0; k < 3; ++k)
            bound.push_back(
              {model.joint_nodes[j][k],
               model.joint_nodes[j][3 + k],
               prm.crack_conductance * model.joint_area0[j] / 3.});
        heat.split_nodes(root, bound);
      }
    contact.normal_force_across_joints(model, force);
    std::vector<CrackLink> links;
    n_touching = 0;
    for (const auto j : broken)
      {
        const double A = model.joint_area0[j];
        const double h = prm.crack_conductance_at(force[j] / A);
        if (h <= 0)
          continue;
        ++n_touching;
        for (unsigned int k = 0; k < 3; ++k)
          links.push_back(
            {model.joint_nodes[j][k], model.joint_nodes[j][3 + k], h * A / 3});
      }
    heat.set_crack_links(std::move(links));
  }
} // namespace fdem
