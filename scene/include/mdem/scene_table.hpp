// The parameter table: every parameter of a run, one entry each, and the only place a default is
// written. The Scene's members (scene.hpp), parsing, the range checks, `mdem check`'s output
// (to_toml), `mdem params` and docs/scene.md all come from it; the kernels' parameter structs take
// their values from the Scene (mdem/biaxial/laws.hpp), tests and benchmarks from Scene{} or
// table1_law(). The defaults are the paper's alpha = 5 biaxial test (Iwashita & Oda 1998, Table 1).
//
//   X(section, name, type, default, unit, range, doc)
//
// unit: "-" dimensionless, "" for flags and strings, else SI (or d50, the mean diameter). range: the
// values a key takes alone (positive(), non_negative(), at_least(n), closed(lo, hi),
// closed_open(lo, hi), open_closed(lo, hi), open_open(lo, hi), one_of("a|b"), any(); a list's
// every value, .every("radius") naming them; .because("why") gives the reason in the message); rules that tie keys together are in validate() (scene.cpp). A new parameter is one
// entry here.
#pragma once

// clang-format off
#define MDEM_SCENE_SECTIONS(S)                                                                          \
  S(specimen,    Specimen,    "the inner discs and the loading frame")                                 \
  S(contact,     Contact,     "the MDEM contact law between discs (Table 1)")                          \
  S(wall,        WallLaw,     "the contact law at the platens")                                        \
  S(membrane,    Membrane,    "the flexible lateral membranes (chains of discs)")                      \
  S(loading,     Loading,     "consolidation pressure and strain-controlled compression")              \
  S(preparation, Preparation, "generation, radius growth and consolidation to p0")                     \
  S(time,        Time,        "time step")                                                             \
  S(neighbour,   Neighbour,   "contact detection")                                                     \
  S(tracers,     Tracers,     "the grid of flagged discs (the paper's black discs)")                   \
  S(output,      Output,      "history rows and VTU snapshots")                                        \
  S(analysis,    Analysis,    "rotation, local strain, shear band and band stresses (paper section 4)") \
  S(run,         Run,         "execution")

#define MDEM_SCENE_specimen(X)                                                                          \
  X(specimen, count, std::int64_t, 15840, "-", closed_open(1, 2147483648.0).because("disc ids are 32-bit"), \
    "inner discs")                                                                                      \
  X(specimen, radii, std::vector<double>, (std::vector<double>{0.004, 0.005, 0.006}), "m",              \
    positive().every("radius"),                                                                         \
    "disc radii")                                                                                       \
  X(specimen, fractions, std::vector<double>, (std::vector<double>{1.0, 1.0, 1.0}), "-",                 \
    non_negative().every("fraction"),                                                                   \
    "relative numbers of each radius (same length as radii; radii given alone: equal numbers)")        \
  X(specimen, density, double, 2600.0, "kg/m^3", positive(), "disc density")                           \
  X(specimen, seed, std::int64_t, 1, "-", any(), "generation seed (same seed, same specimen)")         \
  X(specimen, width, double, 0.85, "m", positive(),                                                    \
    "loading frame width (neither it nor height given, specimen.count given: 0.85 m scaled with the "   \
    "discs' area, keeping the paper's solid fraction and aspect ratio; docs/model.md)")                 \
  X(specimen, height, double, 1.85, "m", positive(), "loading frame height (scaled as width)")           \
  X(specimen, file, std::string, "", "", any(), "CSV x,y,r[,vx,vy,omega] in SI units, the discs at its coordinates; \"\": generate") \
  X(specimen, boundaries, std::string, "biaxial", "", one_of("biaxial|box|none"),                      \
    "platens and membranes (the generated specimen), a rigid box around a file's discs, or nothing")

#define MDEM_SCENE_contact(X)                                                                           \
  X(contact, kn, double, 1.0e8, "N/m", positive(), "normal stiffness")                                 \
  X(contact, ks, double, 1.0e7, "N/m", positive(), "shear stiffness")                                  \
  X(contact, kr, double, 7.0e2, "N m/rad", non_negative(), "rolling stiffness")                        \
  X(contact, damping_ratio, double, 0.05, "-", closed_open(0, 1),                                       \
    "fraction of critical, normal and shear dashpots")                                                  \
  X(contact, eta_r, double, 1.0e-2, "N m s/rad", non_negative(), "rolling dashpot")                    \
  X(contact, mu, double, 0.49, "-", non_negative(), "inter-particle friction")                         \
  X(contact, cohesion, double, 0.0, "N", non_negative(), "shear cohesion c")                           \
  X(contact, alpha, double, 5.0, "-", non_negative(), "rolling resistance coefficient (0: free rolling)") \
  X(contact, moment_cohesion, double, 0.0, "N m", non_negative(), "rolling cohesive moment M_c")       \
  X(contact, rolling_lever, std::string, "contact_chord", "",                                           \
    one_of("contact_chord|mean_radius|min_radius|effective_radius|contact_width|fixed"),                \
    "the rolling lever B: 2 sqrt(2 R* delta), the overlap chord (docs/model.md); (r_i + r_j)/2, "       \
    "min(r_i, r_j), R* = r_i r_j/(r_i + r_j), 2 sqrt(R* delta), or rolling_length")                     \
  X(contact, rolling_length, double, 0.0, "m", non_negative(), "B of every contact when rolling_lever = \"fixed\"")

#define MDEM_SCENE_wall(X)                                                                              \
  X(wall, mu, double, 0.36, "-", non_negative(), "platen friction")                                    \
  X(wall, alpha, double, 0.0, "-", non_negative(), "rolling resistance at the platens (B = r)")

#define MDEM_SCENE_membrane(X)                                                                          \
  X(membrane, radius, double, 0.008, "m", positive(), "chain disc radius")                             \
  X(membrane, density, double, 2600.0, "kg/m^3", positive(), "chain disc density")                     \
  X(membrane, k_link, double, 1.0e7, "N/m", positive(), "link stiffness (the links resist stretching only)") \
  X(membrane, damping_ratio, double, 0.05, "-", closed_open(0, 1), "link dashpot, fraction of critical") \
  X(membrane, local_damping, double, 0.7, "-", closed_open(0, 1),                                       \
    "Cundall local damping of the chain discs (a boundary device)")

#define MDEM_SCENE_loading(X)                                                                           \
  X(loading, confining_pressure, double, 1.32e5, "Pa", positive(), "p0")                               \
  X(loading, cycles, std::int64_t, 300000, "-", at_least(1),                                            \
    "compression cycles to the final axial strain (step_relax: the cycles of platen motion; sets the speed; " \
    "boundaries = \"none\": the cycles of the run)")                                                     \
  X(loading, axial_strain, double, 0.055, "-", open_open(0, 0.5), "final eps11 (compression positive)") \
  X(loading, mode, std::string, "constant_rate", "", one_of("constant_rate|step_relax"),                \
    "constant platen speed, or steps of step_strain at that speed, each held until the "               \
    "unbalanced-force ratio is below relax_tolerance")                                                  \
  X(loading, step_strain, double, 5.5e-4, "-", positive(), "step_relax: axial strain per step (divides every stage)") \
  X(loading, relax_tolerance, double, 1.0e-4, "-", positive(),                                          \
    "step_relax: a hold ends when the unbalanced-force ratio is below this")                            \
  X(loading, relax_check, std::int64_t, 100, "-", at_least(1), "step_relax: cycles between the checks of a hold") \
  X(loading, relax_max_cycles, std::int64_t, 20000, "-", at_least(1), "step_relax: a hold ends after this many cycles")

#define MDEM_SCENE_preparation(X)                                                                       \
  X(preparation, friction, double, 0.0, "-", non_negative(), "inter-particle friction while compacting") \
  X(preparation, local_damping, double, 0.7, "-", closed_open(0, 1),                                    \
    "Cundall local damping while preparing (off in compression)")                                       \
  X(preparation, initial_scale, double, 0.75, "-", open_closed(0, 1),                                   \
    "radii start at this fraction of their size, then grow")                                            \
  X(preparation, frame_solid_fraction, double, 0.835, "-", closed_open(0, 0.9),                         \
    "generate in the frame shrunk so that the full-size discs fill this fraction of it (0: the frame as given)") \
  X(preparation, dt, double, 0.0, "s", non_negative(),                                                  \
    "time step while preparing (0: 2 time.dt, or 0.85 of the preparation's critical step if smaller); " \
    "the compression keeps time.dt")                                                                    \
  X(preparation, growth_cycles, std::int64_t, 2500, "-", at_least(0), "cycles of radius growth")        \
  X(preparation, max_cycles, std::int64_t, 400000, "-", at_least(1), "consolidation gives up after this many cycles") \
  X(preparation, check_every, std::int64_t, 500, "-", at_least(1), "cycles between equilibrium checks") \
  X(preparation, stress_tolerance, double, 1.0e-3, "-", positive(), "|sigma - p0|/p0 for sigma11, sigma22, platens") \
  X(preparation, compact_tolerance, double, 0.01, "-", non_negative(),                                  \
    "the same for the compaction in the rigid frame, and its unbalanced-force ratio (0: "               \
    "stress_tolerance and unbalanced_tolerance)")                                                       \
  X(preparation, lateral_tolerance, double, 1.0e-2, "-", positive(),                                    \
    "|sigma22 - p0|/p0 once the membranes confine (their grooved contact with the specimen limits it)") \
  X(preparation, unbalanced_tolerance, double, 1.0e-3, "-", positive(), "mean unbalanced force / mean contact force") \
  X(preparation, stable_checks, std::int64_t, 5, "-", at_least(1), "consecutive checks that must pass") \
  X(preparation, servo_gain, double, 0.5, "-", open_closed(0, 1),                                       \
    "wall servo: fraction of the stress error removed per cycle")                                       \
  X(preparation, max_wall_speed, double, 0.05, "m/s", positive(), "wall servo speed limit")

#define MDEM_SCENE_time(X)                                                                              \
  X(time, dt, double, 1.0e-5, "s", positive(), "time step")                                            \
  X(time, allow_unstable, bool, false, "", any(), "run even when dt exceeds the critical step")        \
  X(time, critical_coordination, std::int64_t, 4, "-", at_least(1), "contacts per disc assumed in the critical step")

#define MDEM_SCENE_neighbour(X)                                                                         \
  X(neighbour, skin, double, 1.0e-3, "m", positive(), "candidate-pair skin")                           \
  X(neighbour, reorder, bool, true, "", any(), "sort the particle arrays into cell order at each rebuild")

#define MDEM_SCENE_tracers(X)                                                                           \
  X(tracers, spacing, double, 0.1, "m", positive(), "grid line spacing in the reference assembly")     \
  X(tracers, half_width, double, 0.005, "m", non_negative(), "a disc is a tracer when its centre is this close to a line")

#define MDEM_SCENE_output(X)                                                                            \
  X(output, record_every, std::int64_t, 1000, "-", at_least(1), "cycles between history rows")         \
  X(output, every, std::int64_t, 0, "-", at_least(0), "cycles between extra snapshots (0: stages only, or without boundaries the first and last cycle)") \
  X(output, stages, std::vector<double>, (std::vector<double>{0.0, 0.011, 0.022, 0.033, 0.044, 0.055}), "-", \
    any(), "eps11 of the snapshots, ascending, in [0, loading.axial_strain]")                           \
  X(output, contacts, bool, true, "", any(), "write the contacts VTU with every snapshot")              \
  X(output, checkpoint_every, std::int64_t, 20000, "-", at_least(0),                                    \
    "cycles between checkpoints, in the preparation and in the compression (0: only on SIGINT/SIGTERM)")

#define MDEM_SCENE_analysis(X)                                                                          \
  X(analysis, enabled, bool, true, "", any(), "analyse the stages when the run ends (also: mdem analyse DIR)") \
  X(analysis, neighbours, double, 10.0, "-", closed(3, 1000).because("a strain fit needs 3 centres"),   \
    "mean disc centres in the local-strain circle")                                                     \
  X(analysis, bands, std::int64_t, 8, "-", closed(2, 64), "observation bands across the main shear band (even)") \
  X(analysis, band_width, double, 0.0, "d50", non_negative(), "width of each observation band (0: half the band thickness)") \
  X(analysis, band_length, double, 0.0, "d50", non_negative(),                                          \
    "length of each band along the main band, centred on the specimen (0: the whole specimen; "        \
    "= band_width: square cells; = bands x band_width: one square)")                                    \
  X(analysis, search_window, double, 8.0, "d50", positive(), "width of the trial strips of the band search")

#define MDEM_SCENE_run(X)                                                                               \
  X(run, threads, std::int64_t, 0, "-", closed(0, 1024),                                                \
    "OpenMP threads (0: up to all cores, fewer while that runs the cycles faster)")                     \
  X(run, kernel, std::string, "fast", "", one_of("fast|reference"),                                     \
    "the contact-wise kernel (reference: one contact at a time, the same bits)")                        \
  X(run, cache, std::string, "", "", any(), "folder of cached reference assemblies (\"\": <out>/../.mdem-cache)")

/// Every parameter, section by section in the order of MDEM_SCENE_SECTIONS.
#define MDEM_SCENE_PARAMETERS(X)                                                                        \
  MDEM_SCENE_specimen(X) MDEM_SCENE_contact(X) MDEM_SCENE_wall(X) MDEM_SCENE_membrane(X)               \
  MDEM_SCENE_loading(X) MDEM_SCENE_preparation(X) MDEM_SCENE_time(X) MDEM_SCENE_neighbour(X)           \
  MDEM_SCENE_tracers(X) MDEM_SCENE_output(X) MDEM_SCENE_analysis(X) MDEM_SCENE_run(X)
// clang-format on
