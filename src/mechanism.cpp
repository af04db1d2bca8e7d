// The compiled mode's mechanism code: the tension distributor, the cascade, the sampled and
// continuous observers, the controller with the library's observer, and the frequency
// responses of a mechanism's loop and of its plant without control
// (include/cablestiff/compiled.hpp).
#include "cablestiff/jet.hpp"
#include "cablestiff/mechanism/cascade.hpp"
#include "cablestiff/mechanism/continuous_observer.hpp"
#include "cablestiff/mechanism/controller.hpp"
#include "cablestiff/mechanism/loop_linearization.hpp"
#include "cablestiff/mechanism/loop_linearization-inl.hpp"
#include "cablestiff/mechanism/observer.hpp"
#include "cablestiff/mechanism/observer-inl.hpp"
#include "cablestiff/mechanism/plant_linearization.hpp"
#include "cablestiff/mechanism/plant_linearization-inl.hpp"
#include "cablestiff/mechanism/tension_distribution.hpp"

template class cablestiff::BasicTensionDistributor<double>;
template class cablestiff::BasicMechanismCascade<double>;
template class cablestiff::BasicContinuousMechanismObserver<double>;
// On the jets that loops of up to 16 states are linearised on (the stand's, the
// cantilever's; detail::LoopJet), once here instead of in every file that linearises.
template class cablestiff::BasicTensionDistributor<cablestiff::Jet<double, 16>>;
template class cablestiff::BasicMechanismCascade<cablestiff::Jet<double, 16>>;
template class cablestiff::BasicMechanismController<cablestiff::MechanismObserver>;
