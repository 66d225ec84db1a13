# Unit tests of the kernels: one ctest per named test.
add_executable(test_kernels test_kernels.cc)
target_link_libraries(test_kernels fdem)
deal_ii_setup_target(test_kernels)
foreach(t uniaxial_stress shear_modulus rotation_objectivity nodal_forces
          viscous_stress mode_I_linear mode_I_munjiza mode_II_linear
          mode_II_munjiza mohr_coulomb mixed_mode irreversible_damage
          shear_cycle_dissipates random_paths_dissipate elastic_fast_path brittle_at_peak
          rocking_joint_is_elastic joint_geometry munjiza_curve)
  add_test(NAME kernels.${t} COMMAND test_kernels ${t})
endforeach()

# Mesh-level verification of the mechanics: one ctest per named test.
add_executable(test_mechanics test_mechanics.cc)
target_link_libraries(test_mechanics fdem)
deal_ii_setup_target(test_mechanics)
target_compile_definitions(test_mechanics PRIVATE FDEM_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
foreach(t patch_uniaxial rigid_rotation p_wave p_wave_stiff_joints mode_I_pull_linear
          mode_I_pull_munjiza mode_I_unload mode_II_shear mohr_coulomb_shear mixed_mode_pull
          momentum thread_determinism mesh_sources energy_balance)
  add_test(NAME mechanics.${t} COMMAND test_mechanics ${t}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# Bad input: the program stops with the intended message and a non-zero exit.
function(add_bad_input_test name regex)
  add_test(NAME bad_input.${name}
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:fdem-tm3d>
            -DPRM=${CMAKE_CURRENT_SOURCE_DIR}/bad_input/${name}.prm
            -DREGEX=${regex}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()
add_bad_input_test(unknown_parameter "No entry with name <young modulus>")
add_bad_input_test(negative_modulus "material 0/young's modulus' must be positive")
add_bad_input_test(poisson_half "poisson's ratio' = 0.5.* must lie in \\[0, 0.5\\)")
add_bad_input_test(missing_mesh "Mesh file '.*does_not_exist.msh' does not exist")
add_bad_input_test(inverted_tet "tetrahedron 2 .* is inverted")
add_bad_input_test(hex_mesh "hexahedron element.*linear tetrahedra only")
add_bad_input_test(time_step_too_large "time/time step' = 0.001 s is above the stable limit")
add_bad_input_test(wrong_type "end time.*does not match the pattern|not of the type|Double")
add_bad_input_test(unknown_boundary_id "boundary id' = 7: the mesh has no boundary face")
add_bad_input_test(bad_function "function' = '0; 0; t\\*\\*': not a valid function")

# The shipped cases run as shipped.
add_test(NAME prm.uniaxial_tension
  COMMAND fdem-tm3d ${CMAKE_SOURCE_DIR}/prm/uniaxial_tension.prm
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(prm.uniaxial_tension PROPERTIES
  PASS_REGULAR_EXPRESSION "broken joints: [1-9][0-9]* mode I,")
add_test(NAME prm.print_parameters COMMAND fdem-tm3d --print-parameters)
set_tests_properties(prm.print_parameters PROPERTIES
  PASS_REGULAR_EXPRESSION "Units: Pa")
set_tests_properties(prm.uniaxial_tension PROPERTIES FIXTURES_SETUP uniaxial_output)
add_test(NAME scripts.plot_statistics
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/plot_statistics.py output/uniaxial_tension
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(scripts.plot_statistics PROPERTIES FIXTURES_REQUIRED uniaxial_output)
# The closed forms the verification report compares with (eq 29-32 and the
# plane-strain stress of a transient radial temperature field).
add_test(NAME scripts.verification_closed_forms
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/verification.py --self-test)

# Heat conduction against closed forms: one ctest per named test.
add_executable(test_heat test_heat.cc)
target_link_libraries(test_heat fdem)
deal_ii_setup_target(test_heat)
target_compile_definitions(test_heat PRIVATE FDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
foreach(t strip_explicit strip_implicit cylinder_steady
          cylinder_explicit_to_steady dirichlet_erfc convergence energy_balance
          sub_stepping step_variable anisotropic_conductivity)
  add_test(NAME heat.${t} COMMAND test_heat ${t}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
add_bad_input_test(negative_conductivity "thermal conductivity' must be positive")
add_bad_input_test(negative_heat_capacity "specific heat' must be positive")
add_bad_input_test(unknown_thermal_boundary_id "thermal boundary conditions/bc 0/boundary id' = 9: the mesh has no boundary face")
add_bad_input_test(heat_step_too_large "heat/time step' = 1e.06 s is above the stable limit")
add_bad_input_test(monitor_outside "Monitor point 'far' at 5 5 5 lies outside the mesh")

add_test(NAME prm.heat_strip
  COMMAND fdem-tm3d ${CMAKE_SOURCE_DIR}/prm/heat_strip.prm
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(prm.heat_strip PROPERTIES
  PASS_REGULAR_EXPRESSION "Done: 300000 heat steps")
add_test(NAME prm.cylinder_steady_heat
  COMMAND fdem-tm3d ${CMAKE_SOURCE_DIR}/prm/cylinder_steady_heat.prm
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(prm.cylinder_steady_heat PROPERTIES
  PASS_REGULAR_EXPRESSION "Steady state: [0-9]+ CG iterations")

# Thermo-mechanical coupling against closed forms.
add_executable(test_coupling test_coupling.cc)
target_link_libraries(test_coupling fdem)
deal_ii_setup_target(test_coupling)
target_compile_definitions(test_coupling PRIVATE FDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
foreach(t free_expansion constrained_bar cylinder_plane_strain
          cracking_outer_heating cracking_inner_heating)
  add_test(NAME coupling.${t} COMMAND test_coupling ${t}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
set_tests_properties(coupling.cylinder_plane_strain PROPERTIES TIMEOUT 900)
add_bad_input_test(step_without_time_step "'step' counts thermal steps, so it needs a")

# Contact between broken-apart tets: one ctest per named test.
add_executable(test_contact test_contact.cc)
target_link_libraries(test_contact fdem)
deal_ii_setup_target(test_contact)
target_compile_definitions(test_contact PRIVATE FDEM_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
foreach(t potential_volume_integral detection_brute_force
          broken_face_inside_a_body compressive_break_hand_over closed_loop_work block_at_rest
          elastic_bounce inclined_plane momentum_collision closed_crack
          platen_velocity)
  add_test(NAME contact.${t} COMMAND test_contact ${t}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
add_bad_input_test(platen_velocity "material 0/velocity. = .0; -0.1. must have 3 expression")

# The sec. 4.3 cracking cases as shipped (mesh, materials, contact, boundary
# and monitor set-up), shortened to 20 coupled steps; their physics to the
# first breaks is tested by coupling.cracking_* on the small variants.
foreach(case cylinder_cracking_outer_heating cylinder_cracking_outer_heating_small
             cylinder_cracking_inner_heating cylinder_cracking_inner_heating_small)
  add_test(NAME prm.${case}
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:fdem-tm3d>
            -DPRM=${CMAKE_SOURCE_DIR}/prm/${case}.prm
            "-DEXTRA=subsection heat| set end time = 20|end"
            "-DREGEX=Done: 20 coupled steps"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_shortened.cmake
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
