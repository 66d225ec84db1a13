# The ctest suite. Each test program holds its tests in one map from name to
# function (the one list of them); fdem_test_program() registers every name
# of that map as the ctest '<prefix>.<name>', read from the source, so a new
# test is added in its .cc file only.
function(fdem_test_program program prefix)
  add_executable(${program} ${program}.cc)
  target_link_libraries(${program} fdem)
  deal_ii_setup_target(${program})
  target_compile_definitions(${program} PRIVATE
    FDEM_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    FDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
               ${CMAKE_CURRENT_SOURCE_DIR}/${program}.cc)
  if(ARGN STREQUAL "NO_TESTS")
    return() # the caller registers them (under mpirun)
  endif()
  file(STRINGS ${program}.cc entries REGEX "^    {\"[A-Za-z0-9_]+\",")
  foreach(entry ${entries})
    if(entry MATCHES "^    {\"([A-Za-z0-9_]+)\",")
      add_test(NAME ${prefix}.${CMAKE_MATCH_1}
               COMMAND ${program} ${CMAKE_MATCH_1}
               WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    endif()
  endforeach()
endfunction()

# Unit tests of the kernels (eq 9-12), mesh-level verification of the
# mechanics, heat conduction, coupling and contact against closed forms.
fdem_test_program(test_kernels kernels)
fdem_test_program(test_mechanics mechanics)
fdem_test_program(test_heat heat)
fdem_test_program(test_coupling coupling)
set_tests_properties(coupling.cylinder_plane_strain PROPERTIES TIMEOUT 900)
fdem_test_program(test_contact contact)
fdem_test_program(test_rock rock)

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

add_bad_input_test(negative_conductivity "thermal conductivity' must be positive")
add_bad_input_test(negative_heat_capacity "specific heat' must be positive")
add_bad_input_test(unknown_thermal_boundary_id "thermal boundary conditions/bc 0/boundary id' = 9: the mesh has no boundary face")
add_bad_input_test(heat_step_too_large "heat/time step' = 1e.06 s is above the stable limit")
add_bad_input_test(monitor_outside "Monitor point 'far' at 5 5 5 lies outside the mesh")
# functions infinite or undefined where they act at t = 0, refused at set-up
add_bad_input_test(heat_infinite_at_start "bc 0/function' = '100/t; 20': component 1 is inf at .*t = 0 s")
add_bad_input_test(initial_temperature_undefined "heat/initial temperature' = '20 \\+ log\\(x - 0.5\\)': component 1 is -?nan")
add_bad_input_test(velocity_undefined_at_start "bc 0/function' = '0; 0; sin\\(t\\)/t': component 3 is -?nan")
# arithmetic limits: a run that could not end, a stable step of 1e-153 s
add_bad_input_test(endless_run "about 2.88867e\\+11 mechanical steps.*would not end")
add_bad_input_test(extreme_modulus "about 1.5[0-9]*e\\+150 mechanical steps")
# every id read from a mesh is checked, in heat-only runs too
add_bad_input_test(material_id_too_large "material id 300: only ids 0 to 255")
add_bad_input_test(grain_fractions "volume fractions' adds up to 1.1.*must add up to 1")
add_bad_input_test(grain_mineral_missing "minerals' names material 3, but the file has no 'material 3' block")
add_bad_input_test(expansion_function "thermal expansion' = '1e-5 \\* temperature': neither a number nor a valid function")
add_bad_input_test(prescribed_with_boundary "bc 0' sets a condition, but 'heat/solver = prescribed'")
add_bad_input_test(crack_heat_implicit "cracks hinder heat = true. splits the thermal nodes .* only .heat/solver = explicit. supports")
add_bad_input_test(crack_heat_no_contact "cracks hinder heat = true. takes the pressure across a crack from the contact: set .contact/enable = true.")
add_bad_input_test(mass_scaling_no_contact "mechanics/mass scaling. = true needs contact")
add_bad_input_test(modulus_factor_mechanical "young.s modulus factor. makes E depend on the temperature, which a mechanical run does not have")
add_bad_input_test(crack_heat_not_coupled "cracks hinder heat = true. needs a coupled run: set .physics = thermo-mechanical.")
add_bad_input_test(grains_too_many_materials "With grains, at most 128 material ids")
# a function that turns NaN during the run: exit 2, naming it, and the last
# good state written
add_test(NAME bad_input.velocity_nan_later
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:fdem-tm3d>
          -DPRM=${CMAKE_CURRENT_SOURCE_DIR}/bad_input/velocity_nan_later.prm
          "-DREGEX=parameter 'boundary conditions/bc 0/function' is not finite.*last good state \\(step 0"
          -DEXIT_CODE=2
          -DFILE=${CMAKE_CURRENT_BINARY_DIR}/output_velocity_nan_later/last_good_state.vtu
          -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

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

add_bad_input_test(step_without_time_step "'step' counts thermal steps, so it needs a")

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

# Entries set on the command line (--set): applied after the file, checked
# like it, echoed, and written with every other value to parameters.prm.
function(add_program_test name regex)
  cmake_parse_arguments(T "EXPECT_FAILURE" "FILE;FILE_REGEX" "ARGS" ${ARGN})
  string(REPLACE ";" "|" args "${T_ARGS}")
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:fdem-tm3d>
            "-DARGS=${args}" "-DREGEX=${regex}"
            -DEXPECT_FAILURE=${T_EXPECT_FAILURE}
            -DFILE=${T_FILE} "-DFILE_REGEX=${T_FILE_REGEX}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_program.cmake
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()
set(uniaxial ${CMAKE_SOURCE_DIR}/prm/uniaxial_tension.prm)
# as shipped the bar breaks from t = 2.6e-4 s on; 100 times stronger it holds
add_program_test(set.overrides_the_file
  "--set material 0/tensile strength=1e9.*Done: [0-9]+ steps, t = 0.00035[0-9]* s; broken joints: 0 mode I, 0 mode II, 0 mode I-II"
  ARGS ${uniaxial} --set "time/end time=3.5e-4"
       --set "material 0/tensile strength=1e9"
       --set "output/directory=output/set_overrides"
  FILE output/set_overrides/parameters.prm
  FILE_REGEX "set tensile strength *= 1e9")
# a block the file does not have is created by --set
add_program_test(set.new_numbered_block "Done: [0-9]+ steps"
  ARGS ${uniaxial} --set "time/end time=1e-6"
       --set "boundary conditions/bc 5/boundary id=2"
       --set "boundary conditions/bc 5/type=fixed"
       --set "output/directory=output/set_new_block"
  FILE output/set_new_block/parameters.prm
  FILE_REGEX "subsection bc 5[^e]*set boundary id = 2")
add_program_test(set.unknown_entry
  "Input error: .*Option --set 'mechanics/mass dampin=2e4': .*No entry with name <mass dampin>"
  EXPECT_FAILURE ARGS ${uniaxial} --set "mechanics/mass dampin=2e4")
add_program_test(set.wrong_value
  "Input error: .*Option --set 'time/end time=soon'.*does not match"
  EXPECT_FAILURE ARGS ${uniaxial} --set "time/end time=soon")
add_program_test(set.unknown_subsection
  "Input error: .*Option --set 'mechanic/mass damping=2e4'"
  EXPECT_FAILURE ARGS ${uniaxial} --set "mechanic/mass damping=2e4")
add_program_test(set.malformed
  "Input error: .*Option --set 'mass damping': write 'path/entry=value'"
  EXPECT_FAILURE ARGS ${uniaxial} --set "mass damping")
add_program_test(set.checked_like_the_file
  "material 0/young's modulus' must be positive"
  EXPECT_FAILURE ARGS ${uniaxial} --set "material 0/young's modulus=-1")

# Method comparisons: two variants of the bar; the weaker breaks first.
add_test(NAME scripts.compare
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_compare.py
          ${CMAKE_SOURCE_DIR}/scripts/compare.py ${uniaxial}
          $<TARGET_FILE:fdem-tm3d>
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME scripts.compare_outputs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_compare_outputs.py
          ${CMAKE_SOURCE_DIR}/scripts/compare_outputs.py output/uniaxial_tension
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(scripts.compare_outputs PROPERTIES FIXTURES_REQUIRED uniaxial_output)
# The architecture's include rule: no module includes one above it.
add_test(NAME architecture.include_layers
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${CMAKE_SOURCE_DIR})

# Checkpoint and resume: a stopped and resumed run writes the same files as
# one never stopped; bad checkpoints are refused clearly.
foreach(t mechanical mechanical_twice sigterm hdf5 heat coupled cracks mass_scaling
          no_checkpoint damaged foreign changed_case)
  add_test(NAME resume.${t}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_resume.py
            $<TARGET_FILE:fdem-tm3d> ${CMAKE_SOURCE_DIR} ${t}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
set_tests_properties(resume.coupled PROPERTIES TIMEOUT 900)

# The VTU files' compression level: the same values, other sizes.
add_test(NAME output.vtu_compression
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_compression.py
          $<TARGET_FILE:fdem-tm3d> ${CMAKE_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# Distributed runs: mpirun -np 1 to 4 (oversubscribed on a small machine)
# write the same files, bit for bit; bad input is refused once, by all.
foreach(t uniaxial contact heat resume checkpoint bad_input too_many
          parts heat_parts contact_parts crack_parts)
  add_test(NAME mpi.${t}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_mpi.py
            $<TARGET_FILE:fdem-tm3d> ${CMAKE_SOURCE_DIR} ${t}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
set_tests_properties(mpi.uniaxial mpi.contact_parts PROPERTIES TIMEOUT 900)
# mpi.checkpoint cuts a checkpoint short with a checksum that passes
add_executable(cut_checkpoint cut_checkpoint.cc)
target_link_libraries(cut_checkpoint fdem)
deal_ii_setup_target(cut_checkpoint)
set_tests_properties(mpi.checkpoint PROPERTIES ENVIRONMENT
  "FDEM_CUT_CHECKPOINT=$<TARGET_FILE:cut_checkpoint>")

# Each process's part of the mesh (LocalModel) against the whole model, on
# 1 to 4 processes.
fdem_test_program(test_distributed distributed NO_TESTS)
file(STRINGS test_distributed.cc entries REGEX "^    {\"[A-Za-z0-9_]+\",")
foreach(entry ${entries})
  if(entry MATCHES "^    {\"([A-Za-z0-9_]+)\",")
    foreach(np 1 2 3 4)
      add_test(NAME mpi.${CMAKE_MATCH_1}_np${np}
        COMMAND mpirun -np ${np} --oversubscribe --bind-to none
                $<TARGET_FILE:test_distributed> ${CMAKE_MATCH_1}
        WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
      set_tests_properties(mpi.${CMAKE_MATCH_1}_np${np} PROPERTIES ENVIRONMENT
        "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
    endforeach()
  endif()
endforeach()

# The command line and the parameter file as a user may get them wrong.
add_program_test(args.threads_not_a_number
  "Option --threads 'abc': give a number of threads from 1 on"
  EXPECT_FAILURE ARGS ${uniaxial} --threads abc)
add_program_test(args.threads_negative
  "Option --threads '-1': give a number of threads from 1 on"
  EXPECT_FAILURE ARGS ${uniaxial} --threads -1)
add_program_test(args.option_without_value "Option '--set' needs a value"
  EXPECT_FAILURE ARGS ${uniaxial} --set)
add_program_test(args.folder_as_prm "is a folder: give the parameter file"
  EXPECT_FAILURE ARGS ${CMAKE_SOURCE_DIR}/prm)
add_program_test(args.empty_prm "the parameter file is empty"
  EXPECT_FAILURE ARGS ${CMAKE_CURRENT_SOURCE_DIR}/inputs/empty.prm)
add_program_test(args.utf8_byte_order_mark "Done: [0-9]+ steps"
  ARGS ${CMAKE_CURRENT_SOURCE_DIR}/inputs/utf8_bom.prm)
add_program_test(args.output_folder_not_creatable
  "Parameter 'output/directory' = '.*uniaxial_tension.prm/out': the folder cannot be created"
  EXPECT_FAILURE ARGS ${uniaxial} --set "output/directory=${uniaxial}/out")
add_bad_input_test(heat_nan_function "temperature is not finite .* after heat step 5 .*'thermal boundary conditions/bc 0/function'")
add_program_test(args.entry_set_twice
  "Warning: 'time/end time' is set on line 3 and again on line 4; the last value is used.*steps to t = 2e-06 s"
  ARGS ${CMAKE_CURRENT_SOURCE_DIR}/inputs/set_twice.prm)
