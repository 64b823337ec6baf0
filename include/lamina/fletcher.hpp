// Fletcher's (1977) thick-plate growth rate of a viscous single-layer fold (benchmarks.md §5).
#pragma once

namespace lamina {

// Dynamic growth rate over the shortening rate, layer / matrix viscosity R, wavelength
// lambda in units of the layer thickness.
double fletcherGrowthRate(double R, double lambdaOverH);

} // namespace lamina
