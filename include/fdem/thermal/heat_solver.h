#ifndef fdem_thermal_heat_solver_h
#define fdem_thermal_heat_solver_h

#include <deal.II/base/index_set.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>

#include <fdem/base/cell_fields.h>
#include <fdem/base/checkpoint.h>
#include <fdem/base/geometry.h>
#include <fdem/base/halo.h>
#include <fdem/base/time_function.h>
#include <fdem/discretization/partition.h>
#include <fdem/thermal/parameters.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace fdem
{
  /// A path for heat across a broken joint: the tet corners (4 t + v) that
  /// face each other on its two sides, and the conductance G = h A / 3 (W/K)
  /// of their third of the face.
  struct CrackLink
  {
    std::uint32_t corner_a, corner_b;
    double        conductance;
  };

  /**
   * Heat conduction on the mesh vertices (paper sec. 3.2-3.3): one
   * temperature per vertex, the DoFs of FE_SimplexP(1), continuous across
   * intact joints (Fig. 6). The heat capacity rho C_p V / 4 is lumped to the
   * nodes. Three solvers share the same operator and boundary conditions:
   * - explicit, the paper's scheme: per-tet constant gradient (eq 16-17),
   *   nodal heat flow (eq 18-19), forward update (eq 20, 22) with
   *   convection (eq 21), prescribed flux and fixed temperatures;
   * - implicit: the theta scheme, Trilinos CG preconditioned by AMG;
   * - steady: the steady state in one solve;
   * - prescribed: no equation, the temperature is a given field T(x, t).
   *
   * The heat runs on its process's part of the mesh (LocalModel; one
   * process: the whole mesh): the tria and DoF handler are the part's, its
   * tets the own tets and the ghosts that share a vertex with them. A
   * thermal node is owned by the process that owns its first tet (the
   * tets' ranges of TetRanges, as the mechanics'); each process computes
   * the heats of the tets that share a vertex with one of its own tets,
   * sums and moves its own nodes, and receives after each (sub-)step the
   * temperatures of the other nodes of those tets from their owners (a
   * Halo). Each node's sum is the one process's sum in the same order, so
   * the temperatures are the same bits for any number of processes. The
   * heat counters are kept per node and added in node order when read.
   * deal.II's DoF numbers of a part differ from the whole mesh's on one
   * process, so the heat numbers the nodes as those (node_number: each
   * process its own nodes, those whose first tet it owns, in the order of
   * those tets, after the processes before) and keeps them in that order.
   * The state is never made whole: the output writes each process's own
   * nodes, a checkpoint each process's nodes at their numbers; the
   * implicit and steady solvers assemble each process's range of tets
   * into Trilinos' distributed matrix, the rows of its own nodes in those
   * numbers.
   */
  class HeatSolver
  {
  public:
    /// The heat on a part of the mesh: @p tria and @p dof_handler are the
    /// part's, @p part its tets' ranges (the mechanics' Partition of the
    /// part), @p mesh_boundary_ids the whole mesh's boundary ids
    /// (LocalModel::boundary_ids). Collective; bad input is refused on
    /// every process alike.
    HeatSolver(const dealii::Triangulation<3>                 &tria,
               const dealii::DoFHandler<3>                    &dof_handler,
               const Parameters::Heat                         &heat,
               const std::vector<Parameters::ThermalBoundary> &boundaries,
               const std::vector<Parameters::ThermalMaterial> &materials,
               const std::vector<double>                      &density,
               const TetRanges                                &part,
               const std::vector<unsigned int> &mesh_boundary_ids);
    ~HeatSolver();

    /// Advance by one thermal step (explicit: in stable sub-steps if asked).
    void
    advance();

    /// Solve for the steady state with the boundary values at the current
    /// time; returns the number of CG iterations.
    unsigned int
    solve_steady();

    /// Gershgorin bound of the stable explicit step of this scheme.
    double
    stable_time_step() const
    {
      return critical_step;
    }

    /// The paper's eq 23 with m = 1, for comparison.
    double
    paper_critical_time_step() const
    {
      return paper_critical_step;
    }

    double
    time_step() const
    {
      return dt;
    }

    unsigned int
    sub_steps() const
    {
      return n_sub_steps;
    }

    /// Throws InstabilityError if a temperature is NaN or infinite, naming
    /// the node, the time and the boundary conditions that act on it (on
    /// every process alike).
    void
    check_finite() const;

    /// The sums and extremes of the nodes, as heat.csv has them.
    /// Collective, from each process's own
    /// nodes (the whole state not needed); every sum is added per 64-tet
    /// block of the nodes' first tets and then in block order, the same
    /// bits for any number of processes.
    struct Totals
    {
      double min_temperature = 0, max_temperature = 0;
      double stored = 0, boundary = 0, flow = 0, crack = 0;
    };
    Totals
    totals() const;

    /// Heat stored since the start, sum C_n (T_n - T_n(0)) (J); with
    /// C_p(T) the sum over the steps of C_n(T) dT_n. Collective as
    /// totals(), as are boundary_heat(), boundary_flow() and crack_heat().
    double
    stored_heat() const;

    /// Heat that entered through the boundaries since the start (J):
    /// convection, flux and the heat that fixed temperatures put in. For
    /// the steady solver 0 (the steady state has no history).
    double
    boundary_heat() const;

    /// Net heat flow into the body through the boundaries (W): the mean
    /// over the last step of the transient solvers, the flow in the steady
    /// state for the steady one (0 up to the solver tolerance).
    double
    boundary_flow() const;

    /// The fastest change of a node's temperature in the last step (K/s).
    double
    temperature_rate() const
    {
      return rate;
    }

    /// The heat flow into the body through each thermal boundary condition
    /// (W; by slot) in the last implicit or steady solve (empty for the
    /// explicit solver).
    const std::vector<double> &
    boundary_flows() const
    {
      return bc_flow;
    }

    /// Heat flux -k grad T of tet t (W/m^2), eq 14 and 17.
    Vec3
    heat_flux(unsigned int t) const;

    /// The heat's cell data of a snapshot, for the own tets of @p fields:
    /// the heat flux (heat_flux_x, _y, _z).
    void
    cell_fields(CellFields &fields) const;

    /// Temperature at barycentric coordinates @p lambda of tet t.
    double
    temperature_in_tet(unsigned int                 t,
                       const std::array<double, 4> &lambda) const;

    /// CG iterations of the last implicit or steady solve.
    unsigned int
    last_iterations() const
    {
      return iterations;
    }

    /// Save or restore the temperatures, time, step and heat counters
    /// (and, once splitting is enabled, the thermal nodes of each corner).
    void
    state(Checkpoint &c);

    /**
     * Cracks that hinder heat (explicit solver only): from now on the
     * thermal nodes may split where joints break, and checkpoints carry
     * which node each tet corner belongs to. @p part_global_tet gives the
     * global id of each tet of the part (LocalModel::global_tet).
     */
    void
    enable_splitting(const std::vector<std::uint32_t> &part_global_tet);

    /**
     * Split the thermal nodes: the corners c = 4 t + v of the tets with the
     * same @p corner_root stay one node (the corners at one mesh vertex that
     * intact joints still tie together); a node whose corners fall into
     * several groups splits, each piece keeping the node's temperature
     * (stored heat unchanged), the first in corner order its number.
     * @p bound: every crack link with the largest conductance it can take,
     * for the stable step; the explicit step is sub-stepped if it has to.
     *
     * On a part of the mesh (collective): @p corner_root is the part's,
     * right at the mesh vertices of its own tets (every tet around such a
     * vertex is in the part). Each process splits the nodes at those
     * vertices as one process would and numbers the new pieces whose
     * first corner is in its own tets, after the whole mesh's nodes and
     * those of the processes before it (so in the whole model's corner
     * order); the owners then send their tets' numbers to the ghosts'
     * copies, twice (a piece's number comes from its first corner's
     * owner, and then every corner's from its tet's owner).
     */
    void
    split_nodes(const std::vector<std::uint32_t> &corner_root,
                const std::vector<CrackLink>     &bound);

    /// The heat paths across broken joints for the next steps: the flow
    /// G (T_b - T_a) between their corners' nodes (none between corners
    /// that are one node).
    void
    set_crack_links(std::vector<CrackLink> links)
    {
      crack_links = std::move(links);
    }

    /// Whether some node has split (more nodes than mesh vertices; on a
    /// part of the mesh: anywhere in the mesh).
    bool
    split() const
    {
      return splitting && n_global_nodes > n_vertex_global;
    }

    /// The thermal nodes of the whole mesh.
    std::uint64_t
    n_thermal_nodes() const
    {
      return n_global_nodes;
    }

    /// The heat that crossed cracks through the links since the start (J,
    /// from side a to side b, summed over the links).
    double
    crack_heat() const;

    double        time = 0;
    unsigned long step = 0;

    /// The nodal temperatures, by the part's local node (node_numbers():
    /// their numbers in the whole mesh).
    const std::vector<double> &
    temperatures() const
    {
      return temperature;
    }
    /// The initial temperature field, before boundary values were imposed.
    const std::vector<double> &
    initial_temperatures() const
    {
      return initial_condition;
    }
    /// The node of each tet corner: corner_nodes()[4 t + v].
    const std::vector<std::uint32_t> &
    corner_nodes() const
    {
      return tet_nodes;
    }
    /// The nodes' positions (3 per node).
    const std::vector<double> &
    node_positions() const
    {
      return node_position;
    }
    /// Set every node to @p T (a test's or a stage's uniform field; the
    /// heat counters are not touched).
    void
    set_uniform_temperature(const double T)
    {
      std::fill(temperature.begin(), temperature.end(), T);
    }
    /// The temperature at corner @p c = 4 t + v of tet t (its node's).
    double
    corner_temperature(const unsigned int c) const
    {
      return temperature[tet_nodes[c]];
    }

  private:
    /// Nodal temperatures, indexed by the part's local node (node_number).
    std::vector<double> temperature;
    /// The number of each local node, increasing: its DoF in the whole mesh
    /// on one process. deal.II's DoFs of the part's handler differ.
    std::vector<std::uint64_t> node_number;
    /// The initial temperature field, before boundary values were imposed.
    std::vector<double> initial_condition;
    /// node of vertex v of tet t: tet_nodes[4 t + v]
    std::vector<std::uint32_t> tet_nodes;
    /// node positions (3 per node)
    std::vector<double> node_position;

  private:
    struct Face
    {
      std::array<std::uint32_t, 3> nodes; ///< DoFs
      std::array<std::uint8_t, 3>  local; ///< vertex numbers in the tet
      std::uint32_t                tet;
      double                       area;
      double                       centre[3];
      std::uint8_t                 bc;
    };

    /// Index of entry (l, m) of a symmetric 4x4 matrix stored as 10 values.
    static unsigned int
    sym4(const unsigned int l, const unsigned int m)
    {
      static const unsigned int idx[4][4] = {{0, 1, 2, 3},
                                             {1, 4, 5, 6},
                                             {2, 5, 7, 8},
                                             {3, 6, 8, 9}};
      return idx[l][m];
    }

    // The common set-up, properties and dispatch (heat_solver.cc).

    /// The set-up of the constructor (@p mesh_boundary_ids: the whole
    /// mesh's boundary ids), in the steps below, then the scheme's.
    void
    set_up(const dealii::Triangulation<3>                 &tria,
           const std::vector<Parameters::ThermalBoundary> &boundaries,
           const std::vector<Parameters::ThermalMaterial> &materials,
           const std::vector<double>                      &density,
           const std::vector<unsigned int>                &mesh_boundary_ids);
    /// The nodes of each tet, their positions, and per tet the
    /// conductivity, the gradients, the conductance matrix and the
    /// capacity; returns each tet's surface area (for eq 23).
    std::vector<double>
    set_up_tets(const std::vector<Parameters::ThermalMaterial> &materials,
                const std::vector<double>                      &density);
    /// The materials' factors of k(T) and C_p(T), and the operator at
    /// factor 1 if some factor is not 1.
    void
    set_up_factors(const dealii::Triangulation<3>                 &tria,
                   const std::vector<Parameters::ThermalMaterial> &materials);
    /// The boundary conditions: their functions, the faces with flux or
    /// convection (sorted by tet) and the fixed nodes; @p mesh_boundary_ids
    /// (the whole mesh's) are the ids a condition may name.
    void
    set_up_boundaries(
      const std::vector<Parameters::ThermalBoundary> &boundaries,
      const std::vector<unsigned int>                &mesh_boundary_ids);
    /// The tets this process computes and its pieces (build_pieces()).
    void
    set_up_work_tets();
    /// Refuses boundary functions that are not finite where they act at
    /// t = 0 and negative heat transfer coefficients; returns per tet the
    /// largest coefficient on its faces (collective).
    std::vector<double>
    check_boundary_values() const;
    /// The initial temperatures (the prescribed field at t = 0 for that
    /// solver).
    void
    set_up_initial_temperature();
    /// A scheme of 'heat/solver': its set-up and one step.
    struct Scheme;
    /// The scheme of prm.solver.
    const Scheme &
    scheme() const;
    /// The local node of deal.II's DoF @p dof on the part.
    unsigned int
    local_node(dealii::types::global_dof_index dof) const;
    /// Node @p n's number in the whole mesh (node_number).
    std::uint64_t
    number_of(const unsigned int n) const
    {
      return node_number[n];
    }
    /// The local node of number @p number (node_number).
    unsigned int
    node_of_number(std::uint64_t number) const;
    /// The fixed temperatures at time @p t: on every node (@p in_step
    /// false, at the set-up) or, in an explicit step, on this process's
    /// nodes, with the heat they put in.
    void
    apply_fixed_temperatures(double t, bool in_step);
    /// The CSR node -> entries of the per-tet heat buffer (the gather).
    void
    build_node_entries();
    /// The lumped capacity of each node: the sum of its tets' shares (of
    /// the tets this process computes, if @p work_only).
    void
    sum_capacities(bool work_only = false);
    /// k(T) and C_p(T): each tet's conductance and capacity at its mean
    /// temperature now, the nodal capacities and the sub-steps from them.
    void
    update_properties();
    /// Throws the InstabilityError of check_finite() for node @p n.
    [[noreturn]] void
    report_not_finite(unsigned int n) const;

    // The heat on several processes and on a part (heat_pieces.cc).

    /// The part's nodes and their numbers (node_number, relevant_node,
    /// first_own_number) for the second constructor. Collective.
    void
    number_part_nodes(const dealii::Triangulation<3> &tria,
                      const TetRanges                &part);
    /// Which nodes, tets and faces this process computes (the explicit
    /// scheme's, the implicit's rows and boundary flows), and the halo of
    /// the temperatures (all of them on one process). Collective; after
    /// each change of the nodes.
    void
    build_pieces();
    /// The other processes' nodes of this process's work tets, from their
    /// owners (temperature_halo).
    void
    receive_temperatures();
    /// The process that owns each node: the owner of its first tet.
    std::vector<unsigned int>
    node_owners() const;
    /// From @p owner (node_owners()): this process's nodes @p own, in
    /// increasing order.
    void
    nodes_by_owner(const std::vector<unsigned int> &owner,
                   std::vector<std::uint32_t>      &own) const;
    /// own_boundary_nodes, from own_faces and own_fixed
    void
    list_boundary_nodes();

    // The explicit scheme (explicit_scheme.cc).

    /// The stable step of the explicit scheme (gershgorin_step(), for
    /// every solver: stable_time_step()) and that of eq 23, from each tet's
    /// surface area @p tet_area and the largest heat transfer coefficient
    /// on its faces @p h_tet.
    void
    set_up_stable_steps(
      const dealii::Triangulation<3>                 &tria,
      const std::vector<Parameters::ThermalMaterial> &materials,
      const std::vector<double>                      &density,
      const std::vector<double>                      &tet_area,
      const std::vector<double>                      &h_tet);
    /// The time step and its sub-steps from the stable step.
    void
    set_up_explicit();
    /// One step of length @p k in n_sub_steps sub-steps, with the heat
    /// the boundaries put in.
    void
    explicit_step(double k);
    /// One sub-step of length @p h (eq 16-22).
    void
    explicit_sub_step(double h);
    /// 2 / (Gershgorin bound of C^{-1} (K + H + links)) with the
    /// convection coefficients at t = 0.
    double
    gershgorin_step(const std::vector<CrackLink> &bound) const;
    /// The explicit sub-steps the current operator needs (at least those of
    /// the set-up).
    void
    set_sub_steps();

    // The implicit and steady schemes (implicit_scheme.cc).

    /// The time step and the matrix's pattern (Implicit).
    void
    set_up_implicit();
    /// One step of length @p k of the theta scheme.
    void
    implicit_step(double k);
    /// The matrix changes (k(T), C_p(T)): the next solve rebuilds it.
    void
    discard_implicit_matrix();
    /// The parameters and the tet system of one solve.
    struct ImplicitSolve;
    /// A solve of the theta scheme with @p theta and @p step_length
    /// (@p steady: of the steady state).
    void
    assemble_and_solve(double theta, double step_length, bool steady);
    /// The constraints of the fixed temperatures at the solve's time,
    /// whether the matrix is rebuilt, and the system (collective).
    void
    assemble(ImplicitSolve &s);
    /// The system of tet t in @p s (its matrix, right-hand side and rows).
    void
    tet_system(unsigned int t, ImplicitSolve &s) const;
    /// CG with the AMG preconditioner; the temperatures from the solution.
    void
    solve_system();
    /// bc_flow and flow from the solution; the heat in and the time.
    void
    sum_boundary_flows(ImplicitSolve &s);

    // The prescribed field (prescribed_field.cc).

    /// Refuses boundary conditions; the time step.
    void
    set_up_prescribed();
    /// The field at the end of a step of length @p k, and the heat it
    /// takes.
    void
    prescribed_step(double k);

    // Split nodes where cracks hinder heat (node_splitting.cc).

    /// Every array indexed by node, from tet_nodes and the vertex arrays.
    void
    rebuild_topology();
    /// A part's split nodes: the whole mesh's node number of each of its
    /// corners becomes its node (the part's nodes those numbers, in
    /// increasing order); the temperatures go with the corners, the heat
    /// counters with the numbers (a new number: 0). Then
    /// rebuild_topology() (collective).
    void
    take_node_numbers(const std::vector<std::uint64_t> &number);
    /// One value per corner of the part's tets, @p per_corner: the owners
    /// send those of their own tets to the ghosts' copies, which take the
    /// values other than @p none (collective; a part of the mesh).
    void
    send_corners_to_ghosts(std::vector<std::uint64_t> &per_corner,
                           std::uint64_t               none) const;
    /// Per mesh vertex (vertex_node), whether it is a vertex of an own tet:
    /// a part holds every tet and joint around it, and so every corner of
    /// its nodes.
    std::vector<char>
    own_tets_vertices() const;
    /// split_nodes() on a part of the mesh.
    void
    split_part(const std::vector<std::uint32_t> &corner_root);

    const dealii::DoFHandler<3> &dof_handler;
    const Parameters::Heat       prm;
    unsigned int                 n_nodes = 0, n_tets = 0;
    /// the nodes of the whole mesh (n_nodes but on a part), and its
    /// vertices
    std::uint64_t n_global_nodes = 0, n_vertex_global = 0;
    /// per tet: the 10 distinct entries of the 4x4 conductance matrix
    std::vector<std::array<double, 10>> conductance;
    std::vector<double>                 volume;
    std::vector<double>                 capacity;     ///< per node
    std::vector<double>                 tet_capacity; ///< rho C_p V / 4
    std::vector<double>                 initial_temperature;
    /// per tet: k_ij and grad N_l (for fluxes)
    std::vector<Mat3>                            conductivity;
    std::vector<std::array<double, 12>>          gradients;
    std::vector<Parameters::ThermalBoundaryType> bc_type;
    std::vector<std::unique_ptr<TimeFunction>>   bc_function;
    std::vector<Face>                            faces; ///< sorted by tet
    std::vector<std::uint32_t> face_start;              ///< CSR tet -> faces
    std::vector<std::uint32_t> fixed_nodes;
    std::vector<std::uint8_t>  fixed_bc;
    /// per node: the slot of the fixed temperature on it, -1 if none
    std::vector<int> fixed_slot;
    // CSR node -> entries of the per-tet heat buffer, for the gather
    std::vector<std::uint32_t> node_entry_start, node_entries;
    std::vector<double>        tet_heat, node_heat;
    std::vector<double>        T_before; ///< at the start of the step
    double       dt = 0, critical_step = 0, paper_critical_step = 0;
    unsigned int n_sub_steps = 1;
    /// the heat in of the implicit and prescribed solvers (the explicit
    /// one's is node_in)
    double              heat_in   = 0;
    double              flow      = 0;
    double              last_step = 0; ///< the length of the last step
    double              rate      = 0;
    std::vector<double> bc_flow;
    unsigned int        iterations = 0;

    struct Implicit;
    /// deletes an Implicit (in implicit_scheme.cc, where it is complete)
    struct DeleteImplicit
    {
      void
      operator()(Implicit *p) const;
    };
    std::unique_ptr<Implicit, DeleteImplicit> implicit;
    /// the field of solver = prescribed (null for the others)
    std::unique_ptr<TimeFunction> prescribed;

    // Split nodes (cracks that hinder heat).
    bool                       splitting      = false;
    unsigned int               n_vertex_nodes = 0; ///< the mesh vertices
    std::vector<std::uint32_t> vertex_node;        ///< per corner, the DoF
    std::vector<double>        vertex_position, vertex_initial,
      vertex_initial_condition;
    std::vector<int>       vertex_fixed_slot;
    std::vector<CrackLink> crack_links;
    std::vector<CrackLink> crack_bound; ///< the links at their largest
    unsigned int           n_sub_steps_initial = 1;
    /// on a part: the global id of each tet (LocalModel::global_tet)
    std::vector<std::uint32_t> global_tet;

    // The solver's pieces: the part's tets by process.
    TetRanges ranges;
    /// the part's DoFs (deal.II's numbers) and the local node of each
    dealii::IndexSet           relevant;
    std::vector<std::uint32_t> relevant_node;
    /// the number of this process's first own node (none: the node count)
    std::uint64_t first_own_number = 0;
    /// the tets sharing a vertex with this process's tets (fixed)
    std::vector<std::uint32_t> work_tets;
    /// this process's nodes, in increasing order, and a flag per node
    std::vector<std::uint32_t> own_nodes;
    std::vector<char>          own_node;
    /// the 64-tet block of each node's first tet (its sums' block)
    std::vector<std::uint32_t> node_block;
    /// the faces with a node of this process, the fixed nodes of it
    std::vector<std::uint32_t> own_faces, own_fixed;
    /// its nodes on those faces or fixed (the boundary heat's), in order
    std::vector<std::uint32_t> own_boundary_nodes;
    /// the temperatures of the other nodes of the work tets
    Halo temperature_halo;
    /// a temperature is not finite somewhere (after the last step)
    bool not_finite = false;
    // Heat counters per node, summed in node order when read: the heat in
    // through the boundary since the start and in the last step (flux,
    // convection, fixed temperatures), the heat across cracks (at the
    // links' side a) and, with C_p(T), sum C dT.
    std::vector<double> node_in, node_step_in, node_across, node_stored;

    // Temperature-dependent properties (material N/conductivity factor,
    // specific heat factor): the factors per material id (null: 1) and the
    // operator at factor 1.
    bool                                            variable_properties = false;
    std::vector<std::unique_ptr<TemperatureFactor>> k_factor, c_factor;
    std::vector<std::uint8_t>                       tet_material;
    std::vector<std::array<double, 10>>             conductance0;
    std::vector<Mat3>                               conductivity0;
    std::vector<double>                             tet_capacity0;
    /// per tet, the conductivity factor of the last update (for fluxes)
    std::vector<double> tet_k_factor;
  };
} // namespace fdem

#endif
