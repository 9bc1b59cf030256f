# App regression tests. Tolerances: the run is deterministic for a given build and thread count
# (every force sum has a fixed order, System::compute_pair_forces), so values agree to the last bits on the
# same machine kind; 1e-6 relative absorbs libm differences between machines, with absolute
# floors at the scale of each quantity's round-off (stresses near zero early in the run).
set(_app ${CMAKE_CURRENT_SOURCE_DIR}/app)
demfe_app_test(compression_short ${_app}/compression_short.prm ${_app}/compression_short.expected.csv
  "step=0,0;time_s=1e-6,1e-12;particles=0,0;contacts=0,0;kinetic_J=1e-6,1e-15;sigma_v_Pa=1e-6,1e-6;sigma_h_Pa=1e-6,1e-6;e=1e-9,0;eps_a=1e-9,1e-12;energy_balance_J=1e-6,1e-12")

set(_data ${CMAKE_CURRENT_SOURCE_DIR}/data)
demfe_cli_error_test(unknown_parameter ${_data}/unknown_parameter.prm "unknown_parameter.prm:3: .*partcle diameter")
demfe_cli_error_test(wrong_type ${_data}/wrong_type.prm "wrong_type.prm:2: .*two millimetres")
demfe_cli_error_test(out_of_range ${_data}/out_of_range.prm "out_of_range.prm:2: .*1.5")
demfe_cli_error_test(missing_file ${_data}/missing.prm "missing.prm: no such scene file")
demfe_cli_error_test(membrane_outside_triaxial ${_data}/membrane_outside_triaxial.prm "lateral boundary = 'bonded-ball membrane' with Scene/procedure = 'platen compression'")

# The shipped scenes must pass `demfe check`.
file(GLOB _scenes ${PROJECT_SOURCE_DIR}/apps/scenes/*.prm)
foreach(scene ${_scenes})
  get_filename_component(n ${scene} NAME_WE)
  add_test(NAME scene_check.${n} COMMAND demfe check ${scene})
  set_tests_properties(scene_check.${n} PROPERTIES LABELS app TIMEOUT 60)
endforeach()

# The shipped accuracy presets apply to an oedometer and a triaxial scene.
file(GLOB _presets ${PROJECT_SOURCE_DIR}/apps/presets/*.prm)
foreach(preset ${_presets})
  get_filename_component(n ${preset} NAME_WE)
  foreach(scene oedometer_silica triaxial_default)
    add_test(NAME preset_check.${n}.${scene}
      COMMAND demfe check ${PROJECT_SOURCE_DIR}/apps/scenes/${scene}.prm --preset ${preset})
    set_tests_properties(preset_check.${n}.${scene} PROPERTIES LABELS app TIMEOUT 60
      PASS_REGULAR_EXPRESSION "${scene}\\.prm: ok")
  endforeach()
endforeach()

# The oedometer: history rows and the equilibrium point of every stage (stages.csv).
demfe_app_test(oedometer_short ${_app}/oedometer_short.prm ${_app}/oedometer_short.expected.csv
  "step=0,0;particles=0,0;sigma_v_Pa=1e-6,1;e=1e-9,0;eps_a=1e-6,1e-12"
  ${_app}/oedometer_short.stages.expected.csv
  "step=0,0;sigma_target_Pa=0,0;sigma_v_Pa=1e-6,1;sigma_h_Pa=1e-6,1;K0=1e-6,1e-9;e=1e-9,0;e_voxel=1e-9,0;sphere_sigma_zz_Pa=1e-6,1")

# Crushing: stages with breakage rounds (particle count, breakages and d_min are exact for a
# given build and thread count), and the creep stages.
demfe_app_test(oedometer_crushing_short ${_app}/oedometer_crushing_short.prm ${_app}/oedometer_crushing_short.expected.csv
  "step=0,0;particles=0,0;breakages=0,0;sigma_v_Pa=1e-6,1;e=1e-9,0;eps_a=1e-6,1e-12"
  ${_app}/oedometer_crushing_short.stages.expected.csv
  "step=0,0;sigma_target_Pa=0,0;sigma_v_Pa=1e-6,1;K0=1e-6,1e-9;e=1e-9,0;particles=0,0;breakages=0,0;d_min_m=1e-9,0")
demfe_app_test(creep_short ${_app}/creep_short.prm ${_app}/creep_short.expected.csv
  "step=0,0;particles=0,0;breakages=0,0;sigma_v_Pa=1e-6,1;e=1e-9,0"
  ${_app}/creep_short.stages.expected.csv
  "step=0,0;sigma_target_Pa=0,0;creep_time_s=1e-12,0;e=1e-9,0;particles=0,0;breakages=0,0")

# Cementation: bonds installed for 5 per particle, checked at the breakage rounds, mode protect
# (intact bonds, particles and breakages exact for a given build and thread count).
demfe_app_test(oedometer_cemented_short ${_app}/oedometer_cemented_short.prm ${_app}/oedometer_cemented_short.expected.csv
  "step=0,0;particles=0,0;breakages=0,0;intact_bonds=0,0;failed_bonds=0,0;sigma_v_Pa=1e-6,1;e=1e-9,0;eps_a=1e-6,1e-12"
  ${_app}/oedometer_cemented_short.stages.expected.csv
  "step=0,0;sigma_target_Pa=0,0;sigma_v_Pa=1e-6,1;K0=1e-6,1e-9;e=1e-9,0;particles=0,0;breakages=0,0;intact_bonds=0,0")

# Physics of the pair (same specimen, same grains): the cemented line lies above the uncemented
# one before crushing (stiffer bonded skeleton; smallest margin 0.0057 at the first stage), and
# its first grain breaks at a stage no lower (2.5 against 2 MPa). Once the grains crush, the
# stage of an avalanche in a 100-grain specimen is a matter of the realization: here the
# cemented specimen's avalanche at 2.5 MPa takes it 0.11 below, and at 3 MPa the two are level;
# see tests/tools/check_line_above.py. 0.003 leaves room for round-off between machines and
# fails if the bonds stop carrying load.
set_tests_properties(app.oedometer_crushing_short app.oedometer_cemented_short PROPERTIES FIXTURES_SETUP cemented_pair)
add_test(NAME app.cemented_line_above_uncemented
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_line_above.py
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/oedometer_cemented_short/stages.csv
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/oedometer_crushing_short/stages.csv 0.003)
set_tests_properties(app.cemented_line_above_uncemented PROPERTIES LABELS app TIMEOUT 60
  FIXTURES_REQUIRED cemented_pair)

# Relaxation-mode breakage checks on the short crushing scene: after a check that broke grains
# the next comes only once the fragments' overlap is released, and quiet stages are checked
# before the check interval (tests/tools/check_relaxation_checks.py). About 30 s.
add_test(NAME app.breakage_relaxation_checks
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_relaxation_checks.py $<TARGET_FILE:demfe>
    ${_app}/oedometer_crushing_short.prm ${CMAKE_CURRENT_BINARY_DIR}/app_runs/breakage_relaxation_checks)
set_tests_properties(app.breakage_relaxation_checks PROPERTIES LABELS app TIMEOUT ${DEMFE_APP_TIMEOUT})

# A script of scripts/ checked on the output of an app test: app.SCRIPT runs
# tests/tools/check_SCRIPT.py with scripts/SCRIPT.py, the run directory of app test RUN and a work
# directory, after the tests that set up FIXTURE (RUN among them).
function(demfe_script_on_run_test script run fixture timeout)
  add_test(NAME app.${script}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_${script}.py
      ${PROJECT_SOURCE_DIR}/scripts/${script}.py
      ${CMAKE_CURRENT_BINARY_DIR}/app_runs/${run}
      ${CMAKE_CURRENT_BINARY_DIR}/app_runs/${script})
  set_tests_properties(app.${script} PROPERTIES LABELS app TIMEOUT ${timeout} FIXTURES_REQUIRED ${fixture})
endfunction()

# The lineage of the breakage log (scripts/breakage_cascade.py): a hand-made log with known
# answers, bad logs refused, and the short crushing run's log, whose every re-broken fragment
# must be traced to the breakage that made it.
demfe_script_on_run_test(breakage_cascade oedometer_crushing_short cemented_pair 60)

# The size of the grains breaking per stage against sigma and e (scripts/breaking_size.py):
# exact power laws of a hand-made run recovered, and each breakage of the short run counted once.
demfe_script_on_run_test(breaking_size oedometer_crushing_short cemented_pair 60)

# Compression lines of several runs on one plot (scripts/plot_compression_lines.py).
demfe_script_on_run_test(plot_compression_lines oedometer_crushing_short cemented_pair 60)

# Coupled DEM–FE membrane: consolidation to 100 kPa (history incl. the membrane's measured sigma3).
demfe_app_test(triaxial_hydrostatic_short ${_app}/triaxial_hydrostatic_short.prm
  ${_app}/triaxial_hydrostatic_short.expected.csv
  "step=0,0;particles=0,0;sigma_v_Pa=1e-6,1;sigma3_Pa=0,1e-9;sigma3_boundary_Pa=1e-6,1;e=1e-9,0;volume_m3=1e-9,0;membrane_contacts=0,0")

# The same at 1 MPa with the membrane stiffened to keep sigma3 d/(E t) = 0.48 (docs/triaxial.md):
# consolidation completes; sigma3 on the membrane and the penetration are pinned.
demfe_app_test(triaxial_hydrostatic_1MPa_short ${_app}/triaxial_hydrostatic_1MPa_short.prm
  ${_app}/triaxial_hydrostatic_1MPa_short.expected.csv
  "step=0,0;particles=0,0;sigma_v_Pa=1e-6,1;sigma3_Pa=0,1e-9;sigma3_boundary_Pa=1e-6,1;e=1e-9,0;volume_m3=1e-9,0;membrane_contacts=0,0;membrane_penetration_m=1e-6,1e-12")

# The same on a sleeve read from meshes/ (the generated mesh written to a Gmsh file) with hinge
# bending: reading the file reproduces the generated sleeve, so the history is that of the
# generated sleeve with bending (checked by hand: identical to the last digit).
demfe_app_test(triaxial_mesh_file_short ${_app}/triaxial_mesh_file_short.prm
  ${_app}/triaxial_mesh_file_short.expected.csv
  "step=0,0;particles=0,0;sigma_v_Pa=1e-6,1;sigma3_Pa=0,1e-9;sigma3_boundary_Pa=1e-6,1;e=1e-9,0;volume_m3=1e-9,0;membrane_contacts=0,0")

# Shear: consolidation, then the platen at 0.05 m/s to 2 % (q, eps_v and sigma3 on the membrane
# pinned).
demfe_app_test(triaxial_shear_short ${_app}/triaxial_shear_short.prm ${_app}/triaxial_shear_short.expected.csv
  "step=0,0;particles=0,0;sigma_v_Pa=1e-6,1;sigma3_boundary_Pa=1e-6,1;q_Pa=1e-6,1;e=1e-9,0;eps_a=1e-6,1e-12;eps_v=1e-6,1e-12;membrane_contacts=0,0")

# Crushable triaxial by strain increments with breakage rounds (the membrane's forces in the
# grain stresses): particle count and breakages exact, the increments' rest points pinned by eps_a.
demfe_app_test(triaxial_crushing_increments_short ${_app}/triaxial_crushing_increments_short.prm
  ${_app}/triaxial_crushing_increments_short.expected.csv
  "step=0,0;particles=0,0;breakages=0,0;sigma_v_Pa=1e-6,1;sigma3_boundary_Pa=1e-6,1;q_Pa=1e-6,1;e=1e-9,0;eps_a=1e-6,1e-12;eps_v=1e-6,1e-12;membrane_contacts=0,0")

# The same shear on the third lateral boundary, the rigid cylinder servo-controlled to sigma3:
# sigma3 on the cylinder, q and eps_v (from the cylinder's radius) pinned.
demfe_app_test(triaxial_servo_cylinder_short ${_app}/triaxial_servo_cylinder_short.prm
  ${_app}/triaxial_servo_cylinder_short.expected.csv
  "step=0,0;particles=0,0;sigma_v_Pa=1e-6,1;sigma_h_Pa=1e-6,1;sigma3_boundary_Pa=1e-6,1;q_Pa=1e-6,1;e=1e-9,0;eps_a=1e-6,1e-12;eps_v=1e-6,1e-12;volume_m3=1e-9,0")

# The same shear with its speed capped by the inertial number (Triaxial/max shear inertial
# number = 3e-4, a third of what 0.05 m/s gives here): the measured I stays under the cap and
# near it (tests/tools/check_inertial_cap.py). About 3 s.
add_test(NAME app.triaxial_inertial_number_cap
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_inertial_cap.py $<TARGET_FILE:demfe>
    ${_app}/triaxial_servo_cylinder_short.prm ${CMAKE_CURRENT_BINARY_DIR}/app_runs/triaxial_inertial_number_cap 3e-4)
set_tests_properties(app.triaxial_inertial_number_cap PROPERTIES LABELS app TIMEOUT ${DEMFE_APP_TIMEOUT})

# The same shear on the second lateral boundary, the bonded-ball membrane: the grain count
# excludes the membrane's 486 balls; sigma3 read by the grains, q and eps_v (from the rows'
# polygons) pinned; hoop reliefs exact.
demfe_app_test(triaxial_bonded_ball_short ${_app}/triaxial_bonded_ball_short.prm
  ${_app}/triaxial_bonded_ball_short.expected.csv
  "step=0,0;particles=0,0;membrane_hoop_reliefs=0,0;sigma_v_Pa=1e-6,1;sigma3_boundary_Pa=1e-6,1;q_Pa=1e-6,1;e=1e-9,0;eps_a=1e-6,1e-12;eps_v=1e-6,1e-12;volume_m3=1e-9,0")

# Cemented triaxial (parallel bonds, Weibull m = 0.5) on the servo cylinder: bonds failing as the
# specimen shears; intact bond count exact, q and eps_v pinned.
demfe_app_test(triaxial_cemented_short ${_app}/triaxial_cemented_short.prm
  ${_app}/triaxial_cemented_short.expected.csv
  "step=0,0;particles=0,0;intact_bonds=0,0;failed_bonds=0,0;sigma_v_Pa=1e-6,1;sigma3_boundary_Pa=1e-6,1;q_Pa=1e-6,1;e=1e-9,0;eps_a=1e-6,1e-12;eps_v=1e-6,1e-12")

# --- robustness: kill with SIGKILL three times at random moments, resume, compare with the
# uninterrupted run byte for byte (tests/tools/kill_resume.py). One scene per kind of state:
# crushing grains (fragments, strengths, RNG, breakage log), cemented grains with bonds failing
# in real time, and the coupled FE membrane through consolidation into shear.
function(demfe_kill_resume_test name scene seed)
  add_test(NAME app.kill_resume_${name}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/kill_resume.py $<TARGET_FILE:demfe> ${scene}
      ${CMAKE_CURRENT_BINARY_DIR}/app_runs/kill_resume_${name} --kills 3 --seed ${seed} ${ARGN})
  set_tests_properties(app.kill_resume_${name} PROPERTIES LABELS "app;robustness" TIMEOUT ${DEMFE_APP_TIMEOUT})
endfunction()
demfe_kill_resume_test(crushing ${_app}/oedometer_crushing_short.prm 7
  --set "Oedometer/maximum stress=2e6" --set "Output/checkpoint interval=10000")
demfe_kill_resume_test(cemented ${_app}/oedometer_cemented_short.prm 3
  --set "Oedometer/maximum stress=2e6" --set "Bonds/check mode=real time" --set "Bonds/breakage mode=delete"
  --set "Output/checkpoint interval=5000")
# The sleeve's prescribed axial motion, hoop growth and pressure corrections (per triangle corner)
# survive them too (tolerance 10 %: corrected, this 10 mm specimen reads sigma3 a few per cent
# low, the platens carrying the pressure on the sleeve around their edges; docs/triaxial.md).
demfe_kill_resume_test(membrane ${_app}/triaxial_hydrostatic_short.prm 2
  --set "Triaxial/consolidation only=false" --set "Triaxial/target axial strain=0.01"
  --set "Triaxial/shear ramp steps=5000" --set "Output/checkpoint interval=2000"
  --set "Output/particle interval=20000" --set "FE membrane/axial motion=affine"
  --set "FE membrane/hoop relief stretch=0.01" --set "FE membrane/pressure correction=membrane tension"
  --set "Triaxial/tolerance=0.1")
# The servo cylinder's PI state (its speed and integral) survives the kills.
demfe_kill_resume_test(servo_cylinder ${_app}/triaxial_servo_cylinder_short.prm 4
  --set "Triaxial/target axial strain=0.1" --set "Output/checkpoint interval=2000")
# The bonded-ball membrane: its rows, clamps, relief count and bonds survive the kills.
demfe_kill_resume_test(bonded_ball ${_app}/triaxial_bonded_ball_short.prm 6
  --set "Triaxial/target axial strain=0.05" --set "Output/checkpoint interval=2000")
# Strain increments with breakage rounds on the membrane: the program's increment count and
# rest counter, the strengths and the breakage log survive the kills.
demfe_kill_resume_test(crushing_triaxial ${_app}/triaxial_crushing_increments_short.prm 5
  --set "Triaxial/target axial strain=0.003" --set "Output/checkpoint interval=5000")

# --- hard cases (docs/robustness.md): the oedometer to 64 MPa in 16 MPa stages with every guard
# at every step; stages reached within 2 %, energy balance within 2 % of the platen work
# (measured 0.5 %), no grain lost.
add_test(NAME app.hardcase_oedometer_64MPa
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_hard_case.py
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/hardcase_oedometer_64MPa --demfe $<TARGET_FILE:demfe>
    --scene ${_app}/oedometer_short.prm --set "Oedometer/maximum stress=64e6" --set "Oedometer/stress increment=16e6"
    --set "Oedometer/unloading stress=-1" --set "Numerics/guard interval=1" --set "Output/energy accounting=true"
    --set "Output/history interval=1000")
set_tests_properties(app.hardcase_oedometer_64MPa PROPERTIES LABELS "app;hardcase" TIMEOUT ${DEMFE_APP_TIMEOUT})
# 64 MPa on the FE membrane: the short hydrostatic scene with the cell pressure raised 640-fold
# and the sleeve stiffened as much (E = 0.9 GPa, a very stiff membrane), so sigma3 d/(E t) stays
# 0.48. Every guard at every step; consolidated when the platens and the membrane contacts read
# 64 MPa within 3 % (the membrane reads 2-3 % low at this pressure on 1.5 mm elements, measured
# -2.3 %); no grain lost. About 20 s.
set(_membrane_64MPa --scene ${_app}/triaxial_hydrostatic_short.prm --set "Triaxial/cell pressure=64e6"
    --set "FE membrane/Young modulus=8.96e8" --set "Triaxial/tolerance=0.03" --set "Numerics/guard interval=1"
    --set "Output/history interval=1000")
add_test(NAME app.hardcase_membrane_64MPa
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_hard_case.py
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/hardcase_membrane_64MPa --stage-tolerance 0.03 --demfe $<TARGET_FILE:demfe>
    ${_membrane_64MPa})
set_tests_properties(app.hardcase_membrane_64MPa PROPERTIES LABELS "app;hardcase" TIMEOUT ${DEMFE_APP_TIMEOUT})
# The same 64 MPa specimen sheared to 20 % at 0.5 m/s (inertial number about 4e-4) with the sleeve
# moving axially with the platens (FE membrane/axial motion = affine): every guard at every step
# (no kinetic-energy runaway, no folded triangle, no grain crossing the sleeve), no grain lost,
# consolidated within 3 %. About 90 s. With the sleeve free axially the same run folds at 14.7 %
# (measured). The pressure is corrected by the sleeve's tension between the platens (FE
# membrane/pressure correction = membrane tension), and sigma3 on the membrane must stay within
# 5 % through the shear: measured 2026-12-18, +2.1 % on average and +3.0 % at most (80 s). This
# specimen is 2.5 grains in radius and the sleeve 640 times latex's stiffness: uncorrected, its
# hoop tension T/r read up to +11.9 % at 20 %.
add_test(NAME app.hardcase_membrane_64MPa_shear
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_hard_case.py
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/hardcase_membrane_64MPa_shear --stage-tolerance 0.03
    --shear-sigma3-tolerance 0.05 --demfe $<TARGET_FILE:demfe> ${_membrane_64MPa}
    --set "Triaxial/consolidation only=false" --set "Triaxial/shear speed=0.5"
    --set "Triaxial/shear ramp steps=5000" --set "FE membrane/axial motion=affine"
    --set "FE membrane/pressure correction=membrane tension")
set_tests_properties(app.hardcase_membrane_64MPa_shear PROPERTIES LABELS "app;hardcase" TIMEOUT ${DEMFE_APP_TIMEOUT})
# The bonded-ball membrane to 20 % axial strain (the short shear scene, about a minute): sigma3
# on the grains within 5 % of the applied (the reference study's check) at every history row
# of the shear, consolidated within 5 %, no grain lost. The membrane before its rows moved
# axially with the platens read +19.6 % at 20 % here (measured), its rings crowding under the
# top platen.
add_test(NAME app.hardcase_bonded_ball_20_percent
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_hard_case.py
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/hardcase_bonded_ball_20_percent --stage-tolerance 0.05
    --shear-sigma3-tolerance 0.05 --demfe $<TARGET_FILE:demfe>
    --scene ${_app}/triaxial_bonded_ball_short.prm --set "Triaxial/target axial strain=0.2"
    --set "Output/history interval=2000")
set_tests_properties(app.hardcase_bonded_ball_20_percent PROPERTIES LABELS "app;hardcase" TIMEOUT ${DEMFE_APP_TIMEOUT})
# 20 % axial strain of the coupled test with a wrinkling latex sleeve: the short shear scene
# (162 grains, 100 kPa, E = 1.4 MPa, tension field) to 20 % with the pressure corrected by the
# sleeve's tension. Every history row of the shear within 5 % of sigma3 (the reference study's
# check), no guard, no grain lost. Measured 2026-12-20 (161 s): +1.4 % on average, +2.6 % at
# worst; at 20 % 653 of the 2184 triangles are wrinkled, 3 slack, none carries compression. With the
# sleeve moving axially with the platens (axial motion = affine) the same run also completes,
# at -1.9 % on average and -4.7 % at worst.
add_test(NAME app.hardcase_membrane_20_percent
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_hard_case.py
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/hardcase_membrane_20_percent --shear-sigma3-tolerance 0.05
    --demfe $<TARGET_FILE:demfe> --scene ${_app}/triaxial_shear_short.prm --set "Triaxial/target axial strain=0.2"
    --set "FE membrane/pressure correction=membrane tension")
set_tests_properties(app.hardcase_membrane_20_percent PROPERTIES LABELS "app;hardcase" TIMEOUT ${DEMFE_APP_TIMEOUT})
# A very stiff sleeve at low pressure: E = 1 GPa at 100 kPa (sigma3 d/(E t) = 6.7e-4, 700 times
# latex's stiffness), every guard at every step. Uncorrected, its own hoop tension confines the
# specimen: its contacts still read +5.5 % after 300000 steps and it never consolidates within
# 5 % (measured 2026-12-20); with pressure correction = membrane tension they read -3.8 % at
# the end of consolidation (3 s). So the check covers both stability and the correction.
add_test(NAME app.hardcase_membrane_stiff
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_hard_case.py
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/hardcase_membrane_stiff --stage-tolerance 0.05 --demfe $<TARGET_FILE:demfe>
    --scene ${_app}/triaxial_hydrostatic_short.prm --set "FE membrane/Young modulus=1e9"
    --set "FE membrane/pressure correction=membrane tension" --set "Triaxial/tolerance=0.05"
    --set "Numerics/guard interval=1")
set_tests_properties(app.hardcase_membrane_stiff PROPERTIES LABELS "app;hardcase" TIMEOUT ${DEMFE_APP_TIMEOUT})
# A very soft sleeve: E = 0.35 MPa, a quarter of latex's stiffness, at 100 kPa (sigma3 d/(E t)
# = 1.9: the sleeve wraps the grains), every guard at every step. It holds with elements of
# 0.5 mm (d/4) and the elastic law carrying the compression (wrinkling = none); measured
# 2026-12-21 (16 s): membrane contacts 101.4 kPa, platens 97.6 kPa, smallest area ratio 0.83.
# With the scene's 0.75 mm elements it folds at the top platen's corner, and with the tension
# field a slack triangle on the platen's side collapses and flips (at 0.75 and at 0.4 mm); at
# E = 0.23 MPa (N = 2.9) 0.4 mm elements fold at the corner too (docs/robustness.md).
add_test(NAME app.hardcase_membrane_soft
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_hard_case.py
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/hardcase_membrane_soft --stage-tolerance 0.05 --demfe $<TARGET_FILE:demfe>
    --scene ${_app}/triaxial_hydrostatic_short.prm --set "FE membrane/Young modulus=3.5e5"
    --set "FE membrane/element size=0.0005" --set "FE membrane/wrinkling=none"
    --set "FE membrane/pressure correction=membrane tension" --set "Triaxial/tolerance=0.05"
    --set "Numerics/guard interval=1")
set_tests_properties(app.hardcase_membrane_soft PROPERTIES LABELS "app;hardcase" TIMEOUT ${DEMFE_APP_TIMEOUT})
# Two threads on 4000 grains (the parallel loops run: more than 4096 items): the killed and
# resumed run equals the uninterrupted one bit for bit, so the result depends neither on the
# interruption nor on how the threads were scheduled.
demfe_kill_resume_test(two_threads ${CMAKE_CURRENT_SOURCE_DIR}/data/tiny.prm 4
  --kills 2 --set "Specimen/particle count=4000" --set "Scene/threads=2"
  --set "Platen compression/target axial strain=0.006" --set "Output/checkpoint interval=500")

# A target voids ratio denser than the grading packs: the run stops with exit code 2 naming the
# densest voids ratio reached by shrinking the grains (0.797 for these 2 mm grains in
# 15 mm x 7 mm, measured). When the relaxation stopped at its step limit the message says so and
# suggests more steps; when it converged it does not.
foreach(_case "relaxed;20000;about 0\\.[0-9]+\n$"
              "capped;100;about 0\\.[0-9]+ with this relaxation, which stopped at Specimen/max relaxation steps = 100 ")
  list(GET _case 0 _name)
  list(GET _case 1 _steps)
  list(GET _case 2 _regex)
  add_test(NAME app.too_dense_specimen_${_name}
    COMMAND ${CMAKE_COMMAND} -DDEMFE=$<TARGET_FILE:demfe> -DMODE=run -DSCENE=${_app}/oedometer_short.prm
      "-DEXTRA=--output ${CMAKE_CURRENT_BINARY_DIR}/app_runs/too_dense_specimen_${_name} --set \"Specimen/voids ratio=0.5\" --set \"Specimen/max relaxation steps=${_steps}\""
      "-DREGEX=is denser than this grading packs here without locked-in stress .* the densest achievable voids ratio is ${_regex}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/app/expect_input_error.cmake)
  set_tests_properties(app.too_dense_specimen_${_name} PROPERTIES LABELS app TIMEOUT 120)
endforeach()
# A run that must fail: `demfe run scene` with the --set entries `extra`, exit code 1, stderr
# matching `regex` (tests/app/expect_run_failure.cmake).
function(demfe_run_failure_test name scene extra regex)
  add_test(NAME app.${name}
    COMMAND ${CMAKE_COMMAND} -DDEMFE=$<TARGET_FILE:demfe> -DSCENE=${scene}
      -DRUN_DIR=${CMAKE_CURRENT_BINARY_DIR}/app_runs/${name} "-DEXTRA=${extra}" "-DREGEX=${regex}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/app/expect_run_failure.cmake)
  set_tests_properties(app.${name} PROPERTIES LABELS "app;robustness" TIMEOUT ${DEMFE_APP_TIMEOUT})
endfunction()
# The inverted-membrane guard end to end: a very soft sleeve (E = 0.1 MPa) at 100 kPa, with the
# scene's 0.75 mm tension-field elements (sigma3 d/(E t) = 6.7, docs/robustness.md: the sleeve
# creases into the voids and at the platen's corner), folds in the pressure ramp; the run stops
# there, naming the fold and, the sleeve being soft for its pressure, the knobs that hold it.
# When the membrane learns to carry this case, this test must change.
demfe_run_failure_test(guard_inverted_membrane ${_app}/triaxial_hydrostatic_short.prm
  "--set \"FE membrane/Young modulus=1e5\""
  "stability guard: inverted membrane at step [0-9]+: [0-9]+ triangles folded over, the first at .*the sleeve is soft for its pressure, N = sigma3 d_mean/.E t. = 6.6[0-9]*: use elements of d_mean/4 or less")
# A servo cylinder capped below the dilation rate: the short servo-cylinder shear at 0.5 m/s (a
# strain rate of 31 /s on this 16 mm specimen) to 20 %, the cylinder's speed capped at 2 mm/s.
# The dilating specimen presses on a cylinder that cannot open fast enough, sigma3 on it climbs
# past the cell pressure, and the run stops naming the cap instead of shearing on at the wrong
# sigma3 (the quick-look preset on the reference specimen did, to 6.8 times the cell pressure:
# docs/accuracy_cost.md). The cemented short shear's brittle failure, which swings sigma3 by
# -45 % for a moment, runs through (app.triaxial_cemented_short).
demfe_run_failure_test(shear_sigma3_lost ${_app}/triaxial_servo_cylinder_short.prm
  "--set \"Container/servo cylinder max speed=0.002\" --set \"Triaxial/shear speed=0.5\" --set \"Triaxial/target axial strain=0.2\""
  "triaxial shear at axial strain [0-9.e-]+: the lateral boundary holds sigma3 = [0-9.e+]+ Pa, [0-9.]+ % off the cell pressure 100000 Pa, for 10000 steps .Triaxial/shear sigma3 tolerance = 0.25.: the servo cylinder moves at most Container/servo cylinder max speed = 0.002 m/s: raise it or lower Triaxial/shear speed .shear speed 0.5 m/s.")
# The oedometer's stress-overshoot limit end to end: the short crushing oedometer with the limit
# lowered to 1.05 from its default of 3 (docs/robustness.md). The
# servo's approach overshoots stage 1's 0.5 MPa by more than 5 % for longer than the scene's 100
# hold steps (about 0.59 MPa at step 25222), and the run stops naming the stage, the limit and the knobs.
demfe_run_failure_test(oedometer_stress_overshoot ${_app}/oedometer_crushing_short.prm
  "--set \"Oedometer/stress overshoot limit=1.05\""
  "oedometer stage 1 .target 500000 Pa.: the platen stress has stayed above 1.05 times 500000 Pa .Oedometer/stress overshoot limit. for 100 steps .sigma_top [0-9.e+]+ Pa, sigma_bottom [0-9.e+]+ Pa.: the stage is not quasi-static -- either a platen too fast to stop on a stiff specimen .lower Oedometer/max platen speed or raise Oedometer/max platen acceleration., or a specimen swelling faster than the platen may retreat.*raise Oedometer/max platen speed, lower Numerics/density scaling step.")
# Interrupted with SIGTERM twice (as by `kill` or a batch system's time limit): each process
# writes a checkpoint and exits with 130, each resume starts from it, the end is identical.
demfe_kill_resume_test(sigterm ${_app}/oedometer_cemented_short.prm 5
  --kills 2 --signal TERM --set "Oedometer/maximum stress=2e6" --set "Bonds/check mode=real time"
  --set "Bonds/breakage mode=delete")

# The triaxial plots: scripts/plot_run.py on a triaxial history (every twelfth row of the main
# job's, tests/data/triaxial_run) writes q-eps_a, eps_v-eps_a, eta-D and the sigma3 check as PNG
# files, and no oedometer plots.
add_test(NAME app.triaxial_plots
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_triaxial_plots.py
    ${PROJECT_SOURCE_DIR}/scripts/plot_run.py ${CMAKE_CURRENT_SOURCE_DIR}/data/triaxial_run
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/triaxial_plots)
set_tests_properties(app.triaxial_plots PROPERTIES LABELS app TIMEOUT 120)

# Critical-state table, lines and plots from a set of triaxial runs (scripts/critical_state.py)
# against synthetic histories with known M, lambda and Gamma.
add_test(NAME app.critical_state
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_critical_state.py
    ${PROJECT_SOURCE_DIR}/scripts/critical_state.py ${CMAKE_CURRENT_BINARY_DIR}/app_runs/critical_state)
set_tests_properties(app.critical_state PROPERTIES LABELS app TIMEOUT 120)

# Breakage, particle count and surface area of a crushing series (scripts/crushing_series.py) on
# the short crushable triaxial run: the area followed through the breakage log must equal the
# final packing's, and logs that disagree with the run must be refused.
set_tests_properties(app.triaxial_crushing_increments_short PROPERTIES FIXTURES_SETUP crushing_triaxial_run)
demfe_script_on_run_test(crushing_series triaxial_crushing_increments_short crushing_triaxial_run 120)

# The membrane-property study driver (scripts/membrane_study.py) on the short shear scene.
add_test(NAME app.membrane_study_driver
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_membrane_study.py
    ${PROJECT_SOURCE_DIR}/scripts/membrane_study.py $<TARGET_FILE:demfe> ${_app}/triaxial_shear_short.prm
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/membrane_study_driver)
set_tests_properties(app.membrane_study_driver PROPERTIES LABELS app TIMEOUT 300)

# The accuracy-cost study driver (scripts/accuracy_study.py) on the short rigid oedometer.
add_test(NAME app.accuracy_study_driver
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_accuracy_study.py
    ${PROJECT_SOURCE_DIR}/scripts/accuracy_study.py $<TARGET_FILE:demfe> ${_app}/oedometer_short.prm
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/accuracy_study_driver)
set_tests_properties(app.accuracy_study_driver PROPERTIES LABELS app TIMEOUT 300)

# Presets over several seeds (scripts/seed_ensemble.py): hand-made runs with exact power laws
# reused and summarised (means, scatter, paired ratios), mismatched runs refused, and the short
# crushing oedometer over two seeds, two runs at a time. About 30 s.
add_test(NAME app.seed_ensemble
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_seed_ensemble.py
    ${PROJECT_SOURCE_DIR}/scripts/seed_ensemble.py $<TARGET_FILE:demfe> ${_app}/oedometer_crushing_short.prm
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/seed_ensemble)
set_tests_properties(app.seed_ensemble PROPERTIES LABELS app TIMEOUT 300)

# The lateral-boundary comparison (scripts/compare_boundaries.py) on the three short shear
# runs: FE membrane, servo cylinder and bonded-ball membrane.
set_tests_properties(app.triaxial_shear_short app.triaxial_servo_cylinder_short app.triaxial_bonded_ball_short
  PROPERTIES FIXTURES_SETUP boundary_pair)
add_test(NAME app.compare_boundaries
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_compare_boundaries.py
    ${PROJECT_SOURCE_DIR}/scripts/compare_boundaries.py ${CMAKE_CURRENT_BINARY_DIR}/app_runs/triaxial_shear_short
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/triaxial_servo_cylinder_short
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/triaxial_bonded_ball_short
    ${CMAKE_CURRENT_BINARY_DIR}/app_runs/compare_boundaries)
set_tests_properties(app.compare_boundaries PROPERTIES LABELS app TIMEOUT 120 FIXTURES_REQUIRED boundary_pair)

# The study scripts' cases: every case's --set overrides must name declared parameters with
# valid values (demfe check on each), so a case cannot fail only after an hour of other cases.
foreach(study crushing_study cemented_study)
  add_test(NAME app.${study}_cases
    COMMAND ${CMAKE_COMMAND} -E env DEMFE=$<TARGET_FILE:demfe> bash ${PROJECT_SOURCE_DIR}/scripts/${study}.sh --check)
  set_tests_properties(app.${study}_cases PROPERTIES LABELS app TIMEOUT 120)
endforeach()
