#include <fdem/coupling/crack_conduction.h>

#include <numeric>

namespace fdem
{
  CrackConduction::CrackConduction(const Parameters::Coupling &coupling,
                                   HeatSolver                 &heat_solver,
                                   const FDEMModel            &model,
                                   const Partition            &partition)
    : prm(coupling)
    , heat(heat_solver)
    , parts(partition)
  {
    // (the part's tets' global ids, for the heat's checkpoints)
    std::vector<std::uint32_t> global(model.n_tets);
    for (unsigned int t = 0; t < model.n_tets; ++t)
      global[t] = parts.global_tet(t);
    heat.enable_splitting(global);
  }

  void
  CrackConduction::update(const FDEMModel    &model,
                          ContactSolver      &contact,
                          const std::uint64_t n_broken)
  {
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
        // (with processes the force is at the processes around the
        // joint: each counts those it owns)
        n_touching += parts.owns_joint(j);
        for (unsigned int k = 0; k < 3; ++k)
          links.push_back(
            {model.joint_nodes[j][k], model.joint_nodes[j][3 + k], h * A / 3});
      }
    heat.set_crack_links(std::move(links));
    n_touching = parts.sum(n_touching);
  }
} // namespace fdem
