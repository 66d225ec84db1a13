#ifndef fdem_contact_contact_solver_h
#define fdem_contact_contact_solver_h

#include <fdem/contact/parameters.h>
#include <fdem/contact/potential.h>
#include <fdem/discretization/fdem_model.h>
#include <fdem/discretization/partition.h>

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace fdem
{
  /// Counters of the contact phase (the statistics' columns).
  struct ContactStatistics
  {
    unsigned int  candidate_pairs      = 0; ///< pairs of the last detection
    unsigned int  active_pairs         = 0; ///< pairs that overlap now
    unsigned long detections           = 0;
    double        total_normal_force   = 0; ///< sum of |f| over active pairs
    double        total_friction_force = 0; ///< sum of |f_t| over them
  };

  /**
   * Contact between tets that broke apart (sec. 2.2): a broad phase that is
   * linear in the number of tets (a uniform-cell sort of the bounding boxes,
   * inflated by a search buffer, equivalent to NBS), the potential normal
   * force, and Coulomb friction with a tangential history per pair
   * (eq 6-8).
   *
   * Only tets with a free face (boundary or broken joint) take part. Two
   * tets across a broken joint are always a pair (the broken face carries no
   * force, contact keeps it from closing through itself), with the normal
   * penalty lowered to the joint's normal stiffness; other pairs are
   * skipped when the two tets are bonded at every mesh vertex they share:
   * their nodes there are tied by a chain of intact joints (tets of one
   * intact body that touch at an edge or a corner). Detection runs again
   * when some node has moved more than half the buffer since the last one,
   * or when a joint broke.
   *
   * Forces go to per-pair buffers that each tet gathers through a CSR map,
   * so the result is bitwise the same for any number of threads.
   */
  class ContactSolver
  {
  public:
    /// @p joint_penalty: the fracture penalty p_f of each joint-law slot
    /// (FDEMModel::joint_material), which sets the contact's normal penalty
    /// across a broken joint.
    ContactSolver(const FDEMModel                                &model,
                  const Parameters::Contact                      &prm,
                  const std::vector<Parameters::ContactMaterial> &materials,
                  const std::vector<double> &joint_penalty);

    /// Add the contact's normal stiffness to the squared highest frequency
    /// @p omega2 of each node (the stable step): any face may touch once its
    /// joint breaks.
    void
    add_stiffness(const FDEMModel &model, std::vector<double> &omega2) const;

    /// The contact's normal stiffness on each node of face @p o of tet
    /// @p t (N/m; the term of add_stiffness is 2 of it over the mass).
    double
    face_stiffness(const FDEMModel &model,
                   unsigned int     t,
                   unsigned int     o) const;

    /// With more than one process: each process holds the candidate pairs
    /// it computes, those with a tet of its own (in the order of the whole
    /// list, a stretch of it), and computes their forces (a pair between
    /// two processes by both, from the same positions, so both get the
    /// same bits). A pair is owned, with its friction history, by the
    /// owner of its tet a (the pairs are sorted by a, so each process owns
    /// one stretch of the whole list). Whether detection is due is decided
    /// from each process's own tets (the largest motion over all); at a
    /// detection the tets that may reach another process's travel to it,
    /// each process finds the pairs of its own tets a and hands those whose
    /// tet b is elsewhere, with their friction histories, to b's owner
    /// (point to point); between detections only the tets across the pairs
    /// between two processes travel (synchronize_pairs). The work of the
    /// forces is kept per block of Partition::block tets (of the pairs'
    /// tet a) and summed in block order when read, the same for any number
    /// of processes.
    ///
    /// The pairs are held in the tets' global ids (so sorted and
    /// checkpointed as one process's), and the tets outside the process's
    /// part of the mesh that reach its own (far tets: those received at a
    /// detection) get slots after the part's tets, with their material,
    /// positions and velocities. The default search buffer is the whole
    /// mesh's (collective). Called once, by the ExplicitSolver.
    void
    set_partition(const FDEMModel &model, const Partition &p);

    /// Detect if needed, compute the pair forces with the velocities of the
    /// last half step and add them to model.f; @p broke: a joint broke in
    /// this step (on any process).
    void
    add_forces(FDEMModel &model, double dt, bool broke);

    /// With more than one process: the positions and velocities of the
    /// tets across the pairs between two processes, from their owners
    /// (after the update, before finish_step).
    void
    synchronize_pairs(FDEMModel &model);

    /// The work of the contact forces of this step with the updated
    /// velocities (call after the position update).
    void
    finish_step(const FDEMModel &model, double dt);

    /// Re-run the broad phase now (and rebuild the tet map). With more than
    /// one process collective: each process receives the positions and
    /// velocities of the others' tets that may reach its own (writing them
    /// into @p model) and finds the pairs of its own tets.
    void
    detect(FDEMModel &model);

    /// Candidate pairs (a < b), sorted, of the last detection: all of them
    /// with one process, with more this process's (a tet of its own).
    const std::vector<std::array<std::uint32_t, 2>> &
    candidates() const
    {
      return pairs;
    }

    /// Every tet of a candidate pair, in the order one process meets them
    /// first (tet a, then b, of each pair in the order of the whole list;
    /// with processes collective: each its own stretch, all-gathered). On
    /// a part of the mesh only this process's own tets, in that order (no
    /// communication).
    std::vector<std::uint32_t>
    pair_tets_in_order() const;

    /// Per node the smallest node it is bonded to at its mesh vertex, as
    /// the last detection found them (for tests: FDEMModel::bonded_roots
    /// gives the same from scratch).
    const std::vector<std::uint32_t> &
    bonds() const
    {
      return bond_root;
    }
    /// The same for the joints' states now (found anew at the mesh
    /// vertices of the joints that changed since; the whole model on every
    /// process, without communication).
    const std::vector<std::uint32_t> &
    bonds_now(const FDEMModel &model)
    {
      update_bonds(model);
      return bond_root;
    }

    /// The tets held in slots outside the model (on a part of the mesh:
    /// those of other parts that reach this one's own tets).
    std::size_t
    far_tets() const
    {
      return far_gid.size();
    }

    /// The same candidates by testing all pairs (O(n^2), for tests).
    std::vector<std::array<std::uint32_t, 2>>
    brute_force_candidates(const FDEMModel &model) const;

    /// What the energies and the statistics add up, per 64-tet block of the
    /// pairs' tet a: the normal and friction work, the friction springs'
    /// stored energy, the active pairs, their normal and friction forces.
    static constexpr unsigned int values_per_block = 6;
    /// Write the values of the blocks b0 <= b < b1 to @p out[(b - b0)
    /// stride + k]: from the state of their pairs' owner, so a process
    /// gives those of its own blocks without the whole state.
    void
    block_values(unsigned int b0,
                 unsigned int b1,
                 double      *out,
                 unsigned int stride) const;
    /// The energies and statistics from the values of every block (as
    /// block_values() gives them, at @p stride), added in block order: the
    /// energy stored in the normal penalty (minus the work of the normal
    /// forces, J), the energy dissipated by friction (minus the work of the
    /// tangential forces less what their springs store, J).
    struct Totals
    {
      double            normal_energy = 0, friction_dissipation = 0;
      ContactStatistics statistics;
    };
    Totals
    totals(const double *all_blocks, unsigned int stride) const;

    double
    buffer() const
    {
      return search_buffer;
    }

    /// The bytes of the candidate pairs held here: the pairs, their state
    /// and the tet map's entries (with processes: this process's pairs).
    std::size_t
    pair_bytes() const
    {
      return pairs.size() * (2 * sizeof(std::uint32_t) +
                             (1 + 3 + 1 + 24 + 3 + 8) * sizeof(double) + 1) +
             tet_entries.size() * sizeof(std::uint32_t);
    }

    /// The counters, with the pairs in contact and their normal force now
    /// (with processes collective: each its own blocks, block_values()).
    ContactStatistics
    statistics_now() const;

    ContactStatistics statistics;

    /// The normal contact force (N) of the last step between the two tets
    /// across each broken joint: @p force[j], 0 where their faces do not
    /// touch (and for intact joints). With processes: collective, each
    /// force from the owner of its pair, sent to the processes that own a
    /// tet at the joint's vertices (those whose nodes its heat links
    /// join); on the others' joints 0.
    void
    normal_force_across_joints(const FDEMModel     &model,
                               std::vector<double> &force) const;

    /// Save or restore the contact's state: bonds, the candidate pairs of
    /// the last detection with their friction histories and force buffers,
    /// the positions at detection, the work of the forces and the counters.
    /// With processes, the checkpoint is in pieces: each process writes its
    /// own pairs (a stretch of the whole list) and taking-part tets; a
    /// whole one is read by keeping this process's pairs, one in pieces
    /// kept in memory holds this process's pairs as they are.
    /// (@p model: with processes, on a part, the positions and
    /// velocities of the pairs' tets from the other processes are written
    /// into it when reading)
    void
    state(Checkpoint &c, FDEMModel &model);

  private:
    /// After the pairs changed: the stretch this process owns, the pairs
    /// of each block of tets, the halo of the pairs between two processes
    /// and every process's number of owned pairs (collective).
    void
    assign_pairs();
    /// The CSR map tet -> (pair, side) of the pairs held here.
    void
    build_tet_map();
    /// From a whole checkpoint on several processes: only the taking-part
    /// tets of this process (into @p active_ids, their global ids) and the
    /// pairs with a tet of its own, with their values.
    void
    read_computed_pairs(Checkpoint &c, std::vector<std::uint32_t> &active_ids);
    /// The per-pair arrays of doubles, their values per pair and their
    /// checkpoint entries (the pairs and pair_active aside): what
    /// read_computed_pairs and state() read and write together.
    struct PairArray
    {
      std::vector<double> *values;
      unsigned int         width; ///< values per pair
      const char          *name;  ///< its checkpoint entry
    };
    std::array<PairArray, 6>
    pair_arrays();
    /// With processes, at a detection: the taking-part tets this process
    /// looks at, in increasing order: its own and those of the others that
    /// may reach them (their boxes overlap the box around the taking-part
    /// tets of one of its blocks of Partition::block tets), whose positions
    /// and velocities it receives now (collective).
    std::vector<std::uint32_t>
    reaching_tets(FDEMModel &model);
    /// The box around the taking-part tets of each own block of
    /// Partition::block tets (its number and the box: 7 numbers, into
    /// @p mine), and the first tet in active_tets of each (and their
    /// number at the end, into @p own_start); from the boxes of
    /// active_tets.
    void
    own_block_boxes(std::vector<double>       &mine,
                    std::vector<unsigned int> &own_start) const;
    /// Per process the own tets whose boxes overlap a block box of its
    /// (@p all: every process's own_block_boxes, all-gathered), each list
    /// in increasing order.
    std::vector<std::vector<std::uint32_t>>
    tets_to_send(const std::vector<double>       &mine,
                 const std::vector<unsigned int> &own_start,
                 const std::vector<double>       &all) const;
    /// The uniform cells of a broad phase (defined in detection.cc).
    struct CellGrid;
    /// The candidate pairs of a detection before they replace the last
    /// ones: the pairs (in global ids), their tets' slots, penalty scales
    /// and friction histories (3 per pair).
    struct FoundPairs
    {
      std::vector<std::array<std::uint32_t, 2>> pairs, slots;
      std::vector<double>                       scale, history;
    };
    /// The stretch [first, second) of @p tets (in the order of the global
    /// ids) that are this process's own.
    std::array<int, 2>
    own_stretch(const std::vector<std::uint32_t> &tets) const;
    /// The pairs (i < j) of @p tets whose boxes (in box, binned in
    /// @p grid) overlap, whose tets are not bonded and no face plane of
    /// which separates the tets by more than the search buffer; those of
    /// the tets i in @p stretch, sorted by a, then by the global id of b.
    void
    find_candidates(const FDEMModel                  &model,
                    const std::vector<std::uint32_t> &tets,
                    const CellGrid                   &grid,
                    std::array<int, 2>                stretch,
                    FoundPairs                       &found) const;
    /// The penalty scale of each pair (@p slots): < 1 across a broken
    /// joint.
    std::vector<double>
    joint_scales(const FDEMModel                                 &model,
                 const std::vector<std::array<std::uint32_t, 2>> &slots) const;
    /// The friction history of the last detection's pairs that are among
    /// @p new_pairs (else 0), 3 per pair.
    std::vector<double>
    carried_history(
      const std::vector<std::array<std::uint32_t, 2>> &new_pairs) const;
    /// With processes: the pairs whose tet b is another process's go to it
    /// too, and this process's stretch of the whole list comes back into
    /// @p found (collective).
    void
    hand_over_pairs(FoundPairs &found) const;
    /// The pairs found replace the last ones: fresh force buffers, the tet
    /// map, the positions at detection and the pairs' owners.
    void
    install_pairs(const FDEMModel &model, FoundPairs &found);
    /// The bonds after joints broke: the nodes at the mesh vertices of
    /// the joints whose state changed since the last call (all of them
    /// the first time), with the same roots as FDEMModel::bonded_roots.
    void
    update_bonds(const FDEMModel &model);
    /// With processes, at a detection: send the tets @p send[r] (this
    /// process's, material, positions and velocities) to each process r,
    /// receive the others' (into the model, or into far slots where the
    /// model has no such tet); returns the slots received, in the order of
    /// their global ids (collective).
    std::vector<std::uint32_t>
    send_tets(const std::vector<std::vector<std::uint32_t>> &send,
              FDEMModel                                     &model);
    /// On a part after a checkpoint was read: the tets of the pairs held
    /// here that are not this process's, from their owners (collective).
    void
    fetch_pair_tets(FDEMModel &model);
    /// The slots of the pairs (pair_slots) from their global ids.
    void
    find_pair_slots();

    /// Tet slots: the model's tets (0 <= s < n_tets), then the far tets.
    const double *
    position(const FDEMModel &model, const std::uint32_t s) const
    {
      return s < n_tets ? &model.x[12 * s] : &far_x[12 * (s - n_tets)];
    }
    const double *
    velocity(const FDEMModel &model, const std::uint32_t s) const
    {
      return s < n_tets ? &model.v[12 * s] : &far_v[12 * (s - n_tets)];
    }
    unsigned int
    material_of(const FDEMModel &model, const std::uint32_t s) const
    {
      return s < n_tets ? model.material[s] : far_material[s - n_tets];
    }
    /// The global id of slot @p s, and the slot of global id @p g.
    std::uint32_t
    global_of(const std::uint32_t s) const
    {
      if (s >= n_tets)
        return far_gid[s - n_tets];
      return partition ? partition->global_tet(s) : s;
    }
    std::uint32_t
    slot_of(std::uint32_t g) const;

    bool
    takes_part(const FDEMModel &model, unsigned int t) const;
    bool
    bonded(const FDEMModel &model, unsigned int a, unsigned int b) const;
    /// The joint between the faces of tets a and b, or -1.
    int
    shared_joint(const FDEMModel &model, unsigned int a, unsigned int b) const;
    bool
    boxes_overlap(unsigned int a, unsigned int b) const;
    void
    compute_boxes(const FDEMModel &model, const std::vector<std::uint32_t> &);

    double              search_buffer;
    unsigned int        n_materials;
    std::vector<double> normal_penalty; ///< per material pair
    /// p_f per joint-law slot (FDEMModel::joint_material: the materials,
    /// then with grains the grain boundaries next to each material)
    std::vector<double> fracture_penalty;
    std::vector<double> penalty_scale; ///< per pair: < 1 across a broken joint
    std::vector<double> tangential_penalty;
    std::vector<double> friction; ///< tan of the fracture friction angle
    /// per node: the smallest node it is bonded to (a chain of intact
    /// joints at its mesh vertex); empty: to be built whole
    std::vector<std::uint32_t> bond_root;
    /// the joints' states the bonds were found for
    std::vector<FailureMode> bond_state;
    /// the mechanical nodes at each mesh vertex (CSR)
    FDEMModel::VertexNodes vertex_nodes;
    /// the tets with a free face (with processes: this process's)
    std::vector<std::uint32_t> active_tets;
    std::vector<double>        box; ///< 6 per tet (min, max)
    /// 12 per active tet: its node positions at the detection
    std::vector<double> x_detect;

    /// whether 'contact/search buffer' was given (else found from the mesh)
    bool buffer_given = false;

    // Pairs of the last detection and their state.
    /// (the tets' global ids: the same as the model's but on a part)
    std::vector<std::array<std::uint32_t, 2>> pairs;
    /// the pairs' tets as slots (position(), velocity(), material_of())
    std::vector<std::array<std::uint32_t, 2>> pair_slots;
    /// the far tets (slots n_tets + k), in the order of their global ids
    std::vector<std::uint32_t> far_gid;
    std::vector<unsigned int>  far_material;
    std::vector<double>        far_x, far_v; ///< 12 each
    /// with processes: the tets of the pairs between two processes, sent
    /// and received after each update
    Partition::Halo           pair_halo;
    const Partition          *partition = nullptr;
    std::vector<double>       history;       ///< 3 per pair: tangential force
    std::vector<double>       spring;        ///< per pair: p_t S_B of the step
    std::vector<double>       pair_force;    ///< 24 per pair: normal, a then b
    std::vector<double>       pair_friction; ///< 3 per pair: on a
    std::vector<double>       pair_weights;  ///< 8 per pair: la, lb
    std::vector<std::uint8_t> pair_active;
    // CSR map tet -> (pair, side) for the gather, of this process's tets
    // (from map_first on)
    std::vector<std::uint32_t> tet_offset, tet_entries;
    unsigned int               map_first = 0;

    /// the pairs this process owns (its tet a): [own_first, own_last)
    std::size_t own_first = 0, own_last = 0;
    /// the first pair of the whole list each process owns, and the number
    /// of pairs at the end
    std::vector<unsigned int> pair_range;
    /// the first pair of each block of Partition::block tets (by tet a),
    /// and the number of pairs at the end
    std::vector<std::uint32_t> block_pairs;
    /// the work of the normal and the friction forces since the start, per
    /// block of tets (each on its own process), summed in block order
    std::vector<double> normal_block_work, friction_block_work;
    /// the whole mesh's blocks; the model's tets (a part's on a part)
    unsigned int n_tet_blocks = 0, n_tets = 0;
  };
} // namespace fdem

#endif
