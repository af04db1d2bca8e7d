# Runs `reproduce` (EXE) with ARGS (the quick sweep) into OUT and checks every figure of
# summary.json: against the paper's printed value where it prints one, an independent
# figure where there is one, and pinned at what the library computes within a few times
# its spread (the reason beside each); a key written but not checked fails. report.md
# must embed its figures.
execute_process(COMMAND ${EXE} --out ${OUT} ${ARGS} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "reproduce failed with ${rc}")
endif()
file(READ ${OUT}/summary.json json)

function(value key out)
  string(REPLACE "." ";" path ${key})
  string(JSON v ERROR_VARIABLE err GET "${json}" ${path})
  if(err)
    message(FATAL_ERROR "summary.json: ${key}: ${err}")
  endif()
  if(NOT v MATCHES "^-?[0-9]")
    message(FATAL_ERROR "summary.json: ${key} is not a finite number: ${v}")
  endif()
  set_property(GLOBAL APPEND PROPERTY cablestiff_checked_keys ${key})
  set(${out} ${v} PARENT_SCOPE)
endfunction()

# awk (in every Debian base system) compares the floats: CMake's math() is integer only.
function(holds key v condition text)
  execute_process(COMMAND awk "BEGIN { v = ${v}; exit !(${condition}) }" RESULT_VARIABLE bad)
  if(bad)
    message(FATAL_ERROR "summary.json: ${key} = ${v}: not ${text}")
  endif()
  message(STATUS "${key} = ${v}: ${text}")
endfunction()

# |value / paper - 1| <= rel: an identified value against the paper's printed one.
function(near key paper_key rel)
  value(${key} v)
  value(${paper_key} p)
  holds(${key} ${v} "(v / ${p} - 1 <= ${rel}) && (1 - v / ${p} <= ${rel})" "within ${rel} of the paper's ${p}")
endfunction()

# |value - expected| <= tol: a deterministic figure pinned at what the library computes,
# tol a few times its spread (the reason is given beside each).
function(pinned key expected tol)
  value(${key} v)
  holds(${key} ${v} "(v - ${expected} <= ${tol}) && (${expected} - v <= ${tol})" "within ${tol} of ${expected}")
endfunction()

# pinned() for KEY:VALUE entries, each within rel of its value's magnitude.
function(pinned_relative rel)
  foreach(entry IN LISTS ARGN)
    string(REPLACE ":" ";" entry ${entry})
    list(GET entry 0 key)
    list(GET entry 1 expected)
    execute_process(COMMAND awk "BEGIN { t = ${rel} * ${expected}; printf \"%.3g\", t < 0 ? -t : t }"
                    OUTPUT_VARIABLE tol)
    pinned(${key} ${expected} ${tol})
  endforeach()
endfunction()

function(between key low high)
  value(${key} v)
  holds(${key} ${v} "(v >= ${low}) && (v <= ${high})" "in [${low}, ${high}]")
endfunction()

# Identification (section 2.1) from the library's seeded noisy records. Against the paper:
# the beam's figures within a few times their error (7.8e-6 f_d, 6.2e-6 f_0, 2.4e-3 zeta;
# m and b within the paper's printed digit, k computed from E, J, L within 6.3e-7); the
# cable and drives within about four standard deviations of the identifier (its 95 %
# intervals' half-widths: kL 1.1e-3, bL 2.0e-3, I1 1.2e-3, bM1 1.3e-3, kt1 8.8e-4,
# I2 1.1e-3, bM2 3.2e-3, kt2 8.8e-4 relative).
near(beam.f_damped_hz paper.beam.f_damped_hz 3e-5)
near(beam.f_undamped_hz paper.beam.f_undamped_hz 3e-5)
near(beam.zeta paper.beam.zeta 1e-2)
near(beam.k paper.beam.k 5e-6)
near(beam.m paper.beam.m 5e-4)
near(beam.b paper.beam.b 8e-3)
near(cable.kL paper.cable.kL 2.5e-3)
near(cable.bL paper.cable.bL 4e-3)
near(drives.I1 paper.drives.I1 2.5e-3)
near(drives.bM1 paper.drives.bM1 3e-3)
near(drives.kt1 paper.drives.kt1 2e-3)
near(drives.I2 paper.drives.I2 2.5e-3)
near(drives.bM2 paper.drives.bM2 7e-3)
near(drives.kt2 paper.drives.kt2 2e-3)
# And each pinned: the records are seeded, so a changed figure is a changed identifier
# or plant; 1e-6 relative leaves room for the order of its arithmetic.
pinned_relative(1e-6 beam.f_damped_hz:10.81071578 beam.f_undamped_hz:10.81083248 beam.zeta:0.004646314127
              beam.k:4604.752879 beam.m:0.9979948864 beam.b:0.6299497181 cable.kL:16439.7471
              cable.bL:130.8732131 drives.I1:0.0007980456744 drives.I2:0.0008746971745
              drives.bM1:0.03499709476 drives.bM2:0.004990777765 drives.kt1:0.1500267795
              drives.kt2:0.2000405713)

# Tracking (Figs. 10, 12) on the default moves: the paper's "about 5e-5 m" in torque mode,
# and every figure pinned at about four times the default integrator's distance from an
# rtol 1e-12 run (test Tracking.DefaultIntegratorEqualsATightToleranceRunTo1e9m: sampled
# torque 4.7e-12 m, sampled position 1.9e-11 m, continuous torque 1.2e-10 m, continuous
# position 9.5e-13 m); a cable force moves by kL times that (1e-6 N).
between(tracking.sampled.torque.peak_error_m 0 5e-5)
pinned(tracking.sampled.torque.peak_error_m 4.155094327e-05 2e-11)
pinned(tracking.sampled.torque.rms_error_m 9.492326083e-06 2e-11)
pinned(tracking.sampled.torque.F2_min_n 29.88678439 1e-6)
pinned(tracking.sampled.torque.F2_max_n 30.15671669 1e-6)
pinned(tracking.sampled.position.peak_error_m 3.312109341e-05 8e-11)
pinned(tracking.sampled.position.rms_error_m 9.418704989e-06 8e-11)
pinned(tracking.sampled.position_ramp_end.peak_error_m 3.131648597e-06 8e-11)
pinned(tracking.sampled.position_ramp_end.rms_error_m 7.881988268e-07 8e-11)
pinned(tracking.continuous.torque.peak_error_m 3.59814382e-05 5e-10)
between(tracking.continuous.position.peak_error_m 0 4e-12)  # the inversion is exact
# The beam alone lags by an order of magnitude more (rtol 1e-7 of its 5.3e-4 m: 1e-10 m).
pinned(tracking.beam_alone.peak_error_m 0.0005322335327 1e-10)

# Frequency responses (Figs. 9, 11) from the quick 20 s sweep, which passes the resonance
# too fast to build it fully (40.16 dB at 10.7996 Hz against the paper's 40.66 dB at
# 10.81 Hz; the full 100 s sweep is within 0.01 dB and 0.002 Hz). Each figure pinned at
# about five times the integrator's share of it (rtol 1e-7 of the response: 1e-6 dB) or,
# for the peak's bin, to 1e-6 Hz; the controlled loops are flat (the paper: 0 dB).
near(frf.beam_alone.peak_hz paper.frf.beam_alone.peak_hz 2e-3)
pinned(frf.beam_alone.peak_hz 10.79956802 1e-6)
pinned(frf.beam_alone.peak_db 40.15694962 5e-6)
# The pre-stressed cables' level (-21.436 dB static, docs/frequency-response.md) at the
# sweep's lowest bin; cables 2 % stiffer would move it by 0.16 dB.
pinned(frf.prestressed.low_frequency_db -21.43644343 5e-6)
between(frf.continuous.torque.max_abs_db 0 0.01)
pinned(frf.continuous.torque.max_abs_db 0.0009320766632 5e-6)
pinned(frf.continuous.torque.chirp_max_abs_db_diff 0.0009320766634 5e-6)
between(frf.continuous.position.max_abs_db 0 2e-5)  # the inversion is exact: 5.2e-6 dB

# Stiffness at the TCP (linear models; their spread is rounding, pinned to 1e-8
# relative). The beam alone's minimum on the 4000-point grid lies between the exact dip
# b sqrt(k/m - b^2 / 4m^2) = 42.7931 N/m and the grid's half-step of 0.124 % off it
# (44.3 N/m).
between(stiffness.beam_alone.min_dynamic_n_per_m 42.7931 44.3)
pinned_relative(1e-8 stiffness.beam_alone.min_dynamic_n_per_m:42.91177145
              stiffness.gain_at_0_01_hz.disturbance_observer:111.1369574
              stiffness.gain_at_0_01_hz.ideal:111.094129 stiffness.gain_at_0_01_hz.observer:56.64546007
              stiffness.min_dynamic_n_per_m.disturbance_observer:7000.917361
              stiffness.min_dynamic_n_per_m.ideal:7325.191449 stiffness.min_dynamic_n_per_m.observer:9944.641563
              stiffness.static_gain.disturbance_observer:111.1369574 stiffness.static_gain.ideal:111.094129
              stiffness.static_gain.observer:60.64959526)
# The integral holds the true tip with ideal measurement and with the disturbance
# observer (unbounded static stiffness), not with the plain observer.
pinned(stiffness.static_unbounded.ideal 1 0)
pinned(stiffness.static_unbounded.disturbance_observer 1 0)
pinned(stiffness.static_unbounded.observer 0 0)

# Chatter in orthogonal cutting (K_f = 1e9 N/m^2) on the linearised compliances. The beam
# alone is one mode, whose absolute limit has the closed form 2 k zeta (1 + zeta) / K_f
# (k = 3 E J / L^3 = 4604.752879 N/m, zeta = 4.635e-3: 4.288390908e-8 m, to the summary's
# 10 digits); the others pinned at 1e-8 relative (a golden-section search on the model:
# its spread is rounding).
pinned(chatter.beam_alone.b_lim_abs_m 4.288390908e-08 1e-17)
pinned(chatter.prestressed.b_lim_abs_m 0.0001720431998 1.7e-12)
pinned(chatter.torque.b_lim_abs_m 7.389498276e-06 7.4e-14)
pinned(chatter.position.b_lim_abs_m 7.322685493e-06 7.3e-14)
pinned(chatter.controlled_over_beam 172.3140086 1.7e-6)

# Mechanisms (docs/mechanisms.md). The three-mode cantilever's undamped frequencies
# against the independent Euler-Bernoulli figures f_1 (beta_n / beta_1)^2 (10.8109,
# 67.7508, 189.7041 Hz, to half a unit of their last digit). The quill's 1 mm circle at
# 2 Hz under its exact model: the continuous loop linearises exactly, so the TCP error is
# the integrator's (rtol 1e-10: 6.6e-13 m; pinned below 3e-11 m, the test's bound), and
# the cable forces stay in the window [10, 100] N, pinned at 1e-6 N (the forces move by
# kL / L times the integrator's error).
pinned(mechanisms.cantilever.f_hz.1 10.8109 5e-5)
pinned(mechanisms.cantilever.f_hz.2 67.7508 5e-5)
pinned(mechanisms.cantilever.f_hz.3 189.7041 5e-5)
between(mechanisms.quill4.circle.peak_error_m 0 3e-11)
between(mechanisms.quill4.F_min_n 10 100)
between(mechanisms.quill4.F_max_n 10 100)
pinned(mechanisms.quill4.F_min_n 29.91861 1e-5)
pinned(mechanisms.quill4.F_max_n 30.08139 1e-5)
# The stand's sampled cascade on the two-mode cantilever stays stable; its slowest pole
# is the continuous loop's exp(s Ts) within 8e-7 (tests/test_scenarios.cpp, Spillover), pinned at
# 1e-8 (the map's Jacobian by central differences: ~5e-9 of a column).
between(mechanisms.spillover.m2.spectral_radius 0 1)
pinned(mechanisms.spillover.m2.spectral_radius 0.997086899 1e-8)

# Every key of summary.json other than the paper's own figures is checked above.
function(leaves out)  # ARGN: the path of an object or value in the JSON
  string(JSON type TYPE "${json}" ${ARGN})
  if(NOT type STREQUAL "OBJECT")
    string(JOIN "." key ${ARGN})
    set(${out} ${key} PARENT_SCOPE)
    return()
  endif()
  set(found "")
  string(JSON n LENGTH "${json}" ${ARGN})
  if(n EQUAL 0)
    set(${out} "" PARENT_SCOPE)
    return()
  endif()
  math(EXPR last "${n} - 1")
  foreach(i RANGE ${last})
    string(JSON member MEMBER "${json}" ${ARGN} ${i})
    leaves(below ${ARGN} ${member})
    list(APPEND found ${below})
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()
leaves(all_keys)
get_property(checked GLOBAL PROPERTY cablestiff_checked_keys)
foreach(key IN LISTS all_keys)
  list(FIND checked ${key} at)
  if(at EQUAL -1 AND NOT key MATCHES "^paper[.]")
    message(FATAL_ERROR "summary.json: ${key} is written but not checked")
  endif()
endforeach()

# The paper's stand against the figures of the commit before the generic mechanisms
# (6c67167, the same run: BEFORE, tests/data/summary_paper_stand.json), which the
# stand's preset must keep: every one to 1e-9 relative. Two are round-off, where the
# bounds above stand instead: position mode's continuous tracking error (the
# integrator's, 1e-12 m; 4e-12 m) and its chirp-estimated distance from 0 dB (5.2e-6 dB;
# 2e-5 dB), the inversion being exact.
if(BEFORE)
  set(now "${json}")
  file(READ ${BEFORE} json)
  leaves(before_keys)
  set(pairs "")
  foreach(key IN LISTS before_keys)
    string(REPLACE "." ";" path ${key})
    string(JSON old GET "${json}" ${path})
    string(JSON new ERROR_VARIABLE err GET "${now}" ${path})
    if(err)
      message(FATAL_ERROR "summary.json: ${key}, a figure of the paper's stand, is missing")
    endif()
    set(floor 0)
    if(key STREQUAL "tracking.continuous.position.peak_error_m")
      set(floor 4e-12)
    elseif(key STREQUAL "frf.continuous.position.max_abs_db")
      set(floor 2e-5)
    endif()
    string(APPEND pairs "${key} ${old} ${new} ${floor}\n")
  endforeach()
  set(json "${now}")
  file(WRITE ${OUT}/paper_stand_against_before.txt "${pairs}")
  execute_process(
    COMMAND awk "{ d = $3 - $2; if (d < 0) d = -d; a = $2 < 0 ? -$2 : $2; if (d > 1e-9 * a && d > $4) { print $1 \": \" $3 \" against \" $2 \" before\"; bad = 1 } } END { exit bad }"
            ${OUT}/paper_stand_against_before.txt
    OUTPUT_VARIABLE moved RESULT_VARIABLE bad)
  if(bad)
    message(FATAL_ERROR "summary.json: figures of the paper's stand moved by more than 1e-9 relative:\n${moved}")
  endif()
endif()

file(READ ${OUT}/report.md report)
foreach(fig tracking.png frf.png)
  if(NOT report MATCHES "\\(${fig}\\)")
    message(FATAL_ERROR "report.md does not embed ${fig}")
  endif()
  if(NOT EXISTS ${OUT}/${fig} AND NOT NO_FIGURES)
    message(FATAL_ERROR "missing figure ${OUT}/${fig}")
  endif()
endforeach()
