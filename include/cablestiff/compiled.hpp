#pragma once
/// @file compiled.hpp
/// The compiled mode. Header-only use instantiates the closed loops, their linearisation,
/// the uncontrolled variants' excitation, the observer design, the identification's
/// experiments and regression, and a mechanism's tension distributor, cascade and loop
/// frequency responses in every translation unit that calls them. Linking the target
/// cablestiff::compiled (CMake option CABLESTIFF_COMPILED) defines CABLESTIFF_COMPILED:
/// the headers then declare those instantiations `extern template` for double, and the
/// library holds them once (docs/performance.md, "Build cost"). Function templates list
/// their instances in a macro INSTANCES(EXTERN, ...) that expands to `EXTERN template
/// ...;` declarations: with EXTERN = extern in the header, with EXTERN empty in the
/// library's sources. A class template on its scalar (the mechanism's distributor,
/// cascade, continuous observer and controller) has its definitions in a companion
/// `-inl.hpp` that its header always includes, and `extern template class ...<double>;`
/// after it, the library's sources instantiating it (the distributor and the cascade also
/// on Jet<double, 16>, the jets of the loops of up to 16 states that
/// linearizeMechanismLoop differentiates; a whole observer on jets would instantiate its
/// double-model constructors). Heavy functions that are not templates are declared
/// CABLESTIFF_INLINE in their header and defined in a companion `-inl.hpp`, which the
/// header includes for header-only use and the library compiles once otherwise (the
/// scheme of fmt and spdlog). The library and its programs need the same instruction-set
/// flags: the instances' Eigen fixed-size types follow them.

#ifdef CABLESTIFF_COMPILED
#define CABLESTIFF_INLINE
#else
#define CABLESTIFF_INLINE inline
#endif

/// Expands INSTANCES(EXTERN, mode, observer) for both library observers of one drive mode.
#define CABLESTIFF_FOR_EACH_OBSERVER(INSTANCES, EXTERN, MODE) \
  INSTANCES(EXTERN, MODE, ::cablestiff::LuenbergerObserver)   \
  INSTANCES(EXTERN, MODE, ::cablestiff::DisturbanceObserver)

/// Expands INSTANCES(EXTERN, mode, observer) for every drive mode and library observer.
#define CABLESTIFF_FOR_EACH_LOOP(INSTANCES, EXTERN)                                \
  CABLESTIFF_FOR_EACH_OBSERVER(INSTANCES, EXTERN, ::cablestiff::DriveMode::torque) \
  CABLESTIFF_FOR_EACH_OBSERVER(INSTANCES, EXTERN, ::cablestiff::DriveMode::position)
