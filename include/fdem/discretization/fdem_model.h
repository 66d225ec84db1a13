#ifndef fdem_discretization_fdem_model_h
#define fdem_discretization_fdem_model_h

#include <deal.II/dofs/dof_handler.h>
#include <deal.II/grid/tria.h>

#include <fdem/base/checkpoint.h>
#include <fdem/base/geometry.h>
#include <fdem/discretization/failure_mode.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace fdem
{
  /// A face of a tet on the outer boundary of the mesh.
  struct BoundaryFace
  {
    std::uint32_t                tet;
    std::array<std::uint32_t, 3> nodes; ///< global node ids, outward order
    unsigned int                 boundary_id;
    double                       reference_area;
  };

  /**
   * The FDEM discretisation on flat arrays: every tet owns its 4 nodes
   * (node 4 t + v is vertex v of tet t, the DoFs of
   * FESystem(FE_SimplexDGP(1), 3)), one 6-node joint element ties each pair
   * of tets across an interior face (sec. 2, Fig. 1), and the time loop works
   * on these arrays only.
   */
  struct FDEMModel
  {
    unsigned int n_tets  = 0;
    unsigned int n_nodes = 0;

    // Nodes (3 doubles per node unless noted).
    std::vector<double> X0;   ///< initial coordinates
    std::vector<double> x;    ///< current coordinates
    std::vector<double> v;    ///< velocities
    std::vector<double> f;    ///< total nodal force of the step
    std::vector<double> mass; ///< lumped mass rho V / 4 (eq 13), 1 per node
    std::vector<unsigned int> dof; ///< node*3+c -> DoF of the DG system

    // Tets.
    std::vector<Mat3>   reference_inverse; ///< inverse initial edge matrix
    std::vector<double> volume0;
    std::vector<std::uint8_t>  material;
    std::vector<std::int32_t>  face_joint; ///< 4 per tet: 2 j + side, or -1
    std::vector<std::uint32_t> tet_vertex; ///< 4 per tet: mesh vertex index
    /// grain of each tet (empty: no grain structure)
    std::vector<std::uint32_t> grain;

    // Joints (one per interior face).
    unsigned int n_joints = 0;
    std::vector<std::array<std::uint32_t, 6>>
                               joint_nodes; ///< a0 a1 a2 b0 b1 b2
    std::vector<std::uint32_t> joint_tets;  ///< 2 per joint: a, b
    std::vector<double>        joint_size;  ///< h
    std::vector<double>        joint_area0;
    /// the joint's law: the material id of the weaker tet, or, between two
    /// grains, n_materials + that id (the grain-boundary law next to it)
    std::vector<std::uint8_t> joint_material;
    /// each joint's own f_t and c (Pa): its law's, or Weibull draws
    std::vector<double> joint_tensile_strength, joint_cohesion;
    /// whether any joint's strengths are Weibull draws
    bool                sampled_strengths = false;
    std::vector<double> joint_damage;
    std::vector<double> joint_plastic_slip;   ///< 2 per joint, own frame
    std::vector<double> joint_plastic_length; ///< accumulated plastic slip
    std::vector<double> joint_normal_stress;  ///< sigma of the last step
    /// tau, o and s of each joint's last step off its elastic path (every
    /// step where ExplicitSolver::record_joint_diagnostics() says so):
    /// nothing of the time loop reads them; a joint that stays undamaged
    /// inside its elastic range keeps its last values (o <= o_p there, so
    /// the energies read the same), and a checkpoint holds them for the
    /// damaged and broken joints only (0 for the others: the same file for
    /// any number of processes).
    std::vector<double> joint_shear_stress;
    std::vector<double> joint_opening, joint_slip;
    std::vector<double> joint_work; ///< work done on the joint (J)
    /// 9 per joint: pair deltas of the last step (pair_value())
    std::vector<double>      joint_delta;
    std::vector<FailureMode> joint_state;
    /// 9 per joint: pair forces on face a (pair_value())
    std::vector<double> joint_force;

    /// Joints per group of joint_force and joint_delta.
    static constexpr unsigned int pair_group = 8;

    /**
     * Where value k (3 p + d: component d of node pair p) of joint @p j is
     * in joint_force and joint_delta: they are kept in groups of pair_group
     * joints, value by value (value k of joint j is pair_group entries after
     * value k - 1), so that the time loop reads and writes them for 4 or 8
     * consecutive joints as vectors. A checkpoint has them joint by joint.
     */
    static std::size_t
    pair_value(const unsigned int j, const unsigned int k)
    {
      return std::size_t(j / pair_group) * 9 * pair_group + k * pair_group +
             j % pair_group;
    }

    std::vector<BoundaryFace> boundary_faces;

    // Mesh measures.
    double min_edge = 0, max_edge = 0, min_height = 0;

    /// Build from a tet triangulation and the DG DoFHandler on it. On a
    /// fully distributed triangulation (LocalModel) the tets are its own
    /// and ghost cells, the joints every face between two of them, the
    /// boundary faces those of its own cells.
    void
    build(const dealii::Triangulation<3> &tria,
          const dealii::DoFHandler<3>    &dh);
    /// The same with a DG DoFHandler of its own (for a model that needs
    /// no output through deal.II: tests, the benchmark).
    void
    build(const dealii::Triangulation<3> &tria);

    /// Bytes held by the arrays.
    std::size_t
    memory_consumption() const;

    /// One more than the largest material id of the tets.
    unsigned int
    n_material_ids() const;

    /**
     * What the materials make of the model: the lumped masses rho V / 4 of
     * eq 13, each joint's material (the weaker of its two tets' by tensile
     * strength; with grains, a joint between two grains takes the slot
     * n_materials + that id, n_materials = density.size()) and, if asked,
     * the joints between different materials broken from the start
     * (pre-existing fractures). Indexed by material id.
     */
    void
    assign_materials(const std::vector<double> &density,
                     const std::vector<double> &tensile_strength,
                     bool                       broken_material_interfaces);

    /// Save or restore what the time loop carries from step to step: node
    /// positions and velocities and the state of every joint (the nodal
    /// forces are computed anew in every step). In a checkpoint in pieces
    /// this process writes the @p nodes and @p joints that are its own.
    void
    state(Checkpoint               &c,
          const Checkpoint::Pieces &nodes,
          const Checkpoint::Pieces &joints);

    /// For each node, the smallest node that a chain of intact joints ties
    /// it to (a union-find over the intact joints' node pairs): the nodes
    /// with one root at a mesh vertex move, and conduct heat, as one.
    std::vector<std::uint32_t>
    bonded_roots() const;

    /// The nodes at each mesh vertex (CSR): those of vertex w are
    /// nodes[offset[w]] .. nodes[offset[w + 1] - 1], in increasing order
    /// (so their tets, node / 4, too).
    struct VertexNodes
    {
      std::vector<std::uint32_t> offset, nodes;
    };
    VertexNodes
    vertex_nodes() const;

    /// Whether joint j lies between two grains.
    bool
    grain_boundary(const unsigned int j) const
    {
      return !grain.empty() &&
             grain[joint_tets[2 * j]] != grain[joint_tets[2 * j + 1]];
    }

    /// One-paragraph summary (tets, joints, boundary faces, sizes).
    std::string
    summary() const;

    /// Index of the joint's node pair k on side s.
    std::uint32_t
    joint_node(const unsigned int j,
               const unsigned int side,
               const unsigned int k) const
    {
      return joint_nodes[j][3 * side + k];
    }
  };
} // namespace fdem

#endif
