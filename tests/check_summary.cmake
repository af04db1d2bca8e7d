# Runs `reproduce` (EXE) with ARGS into OUT and checks summary.json: every key the issue
# lists is present and finite, the identified values and the paper's figures agree
# within the stated tolerances, report.md embeds its figures.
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
  set(${out} ${v} PARENT_SCOPE)
endfunction()

foreach(key beam.f_damped_hz beam.zeta beam.f_undamped_hz beam.k beam.m beam.b cable.kL cable.bL
            drives.I1 drives.I2 drives.kt1 drives.kt2 drives.bM1 drives.bM2
            tracking.sampled.torque.peak_error_m tracking.sampled.torque.rms_error_m
            tracking.sampled.position.peak_error_m tracking.sampled.position.rms_error_m
            tracking.continuous.torque.peak_error_m tracking.continuous.position.peak_error_m
            tracking.beam_alone.peak_error_m tracking.sampled.torque.F2_min_n tracking.sampled.torque.F2_max_n
            frf.beam_alone.peak_hz frf.beam_alone.peak_db frf.prestressed.low_frequency_db
            frf.continuous.torque.max_abs_db frf.continuous.position.max_abs_db
            frf.continuous.torque.chirp_max_abs_db_diff
            stiffness.static_gain.ideal stiffness.static_gain.observer stiffness.static_gain.disturbance_observer)
  value(${key} v)
endforeach()

# |library / paper - 1| <= rel for the identified values and the paper's figures.
function(near key paper_key rel)
  value(${key} v)
  value(${paper_key} p)
  # CMake's math() is integer only: awk (in every Debian base system) compares the floats.
  execute_process(COMMAND awk "BEGIN { d = ${v} / ${p} - 1; if (d < 0) d = -d; exit !(d <= ${rel}) }"
                  RESULT_VARIABLE bad)
  if(bad)
    message(FATAL_ERROR "${key} = ${v}, paper ${p}: outside ${rel} relative")
  endif()
  message(STATUS "${key} = ${v} (paper ${p}, tolerance ${rel})")
endfunction()

near(beam.f_damped_hz paper.beam.f_damped_hz 1e-4)
near(beam.f_undamped_hz paper.beam.f_undamped_hz 1e-4)
near(beam.zeta paper.beam.zeta 0.02)
near(beam.k paper.beam.k 1e-4)
near(beam.m paper.beam.m 2e-3)
near(beam.b paper.beam.b 0.02)
foreach(q cable.kL cable.bL drives.I1 drives.I2 drives.kt1 drives.kt2 drives.bM1 drives.bM2)
  near(${q} paper.${q} 0.05)
endforeach()
near(frf.beam_alone.peak_hz paper.frf.beam_alone.peak_hz 2e-3)
# The quick 20 s sweep passes the resonance too fast to build it fully: 40.16 dB against
# 40.66 dB (the full 100 s sweep: within 0.1 dB).
near(frf.beam_alone.peak_db paper.frf.beam_alone.peak_db 0.02)
near(tracking.sampled.torque.peak_error_m paper.tracking.torque.peak_error_m 0.3)

file(READ ${OUT}/report.md report)
foreach(fig tracking.png frf.png)
  if(NOT report MATCHES "\\(${fig}\\)")
    message(FATAL_ERROR "report.md does not embed ${fig}")
  endif()
  if(NOT EXISTS ${OUT}/${fig} AND NOT NO_FIGURES)
    message(FATAL_ERROR "missing figure ${OUT}/${fig}")
  endif()
endforeach()
