// Portability guard: instantiates every kernel functor inside a __global__ function so that nvcc
// generates (and checks) device code for it. Compile only; nothing here runs.
#include "kernels/contact/force_gather.hpp"
#include "kernels/contact/penalty.hpp"
#include "kernels/fem/hex8_element_update.hpp"
#include "kernels/materials/elastic.hpp"
#include "kernels/materials/high_explosive.hpp"
#include "kernels/materials/j2_plastic.hpp"
#include "kernels/materials/johnson_cook.hpp"
#include "kernels/materials/null_eos.hpp"
#include "kernels/materials/soil.hpp"
#include "kernels/sph/neighbors.hpp"
#include "kernels/sph/sph_update.hpp"
#include "kernels/update/node_update.hpp"

namespace ejecta::guard {

template <class F>
__global__ void reduceKernel(F f, Index n, fem::HexPassSums* out) {
  const Index i = static_cast<Index>(blockIdx.x * blockDim.x + threadIdx.x);
  fem::HexPassSums acc{{1e300, -1}, 0.0, 0.0};
  if (i < n) f(i, acc);
  if (acc.dt.loc >= 0) *out = acc;
}

template <class F>
__global__ void sumKernel(F f, Index n, Real* out) {
  const Index i = static_cast<Index>(blockIdx.x * blockDim.x + threadIdx.x);
  Real acc = 0.0;
  if (i < n) f(i, acc);
  atomicAdd(out, acc);
}

template __global__ void reduceKernel(fem::HexUpdate<materials::ElasticModel>, Index,
                                      fem::HexPassSums*);
template __global__ void reduceKernel(fem::HexUpdate<materials::J2PlasticModel>, Index,
                                      fem::HexPassSums*);
template __global__ void reduceKernel(fem::HexUpdate<materials::JohnsonCookModel>, Index,
                                      fem::HexPassSums*);
template __global__ void reduceKernel(fem::HexUpdateBatch<materials::ElasticModel, 8>, Index,
                                      fem::HexPassSums*);
template __global__ void reduceKernel(fem::HexUpdateBatch<materials::J2PlasticModel, 8>, Index,
                                      fem::HexPassSums*);
template __global__ void reduceKernel(fem::HexUpdateBatch<materials::JohnsonCookModel, 8>, Index,
                                      fem::HexPassSums*);
template __global__ void reduceKernel(
    fem::HexUpdate<materials::NullModel<materials::LinearPolynomialEos>>, Index, fem::HexPassSums*);
template __global__ void reduceKernel(fem::HexUpdate<materials::NullModel<materials::GruneisenEos>>,
                                      Index, fem::HexPassSums*);
template __global__ void reduceKernel(fem::HexUpdate<materials::HighExplosiveModel>, Index,
                                      fem::HexPassSums*);
template __global__ void reduceKernel(fem::HexUpdateBatch<materials::SoilModel, 8>, Index,
                                      fem::HexPassSums*);
template __global__ void sumKernel(update::NodeUpdate, Index, Real*);
template __global__ void sumKernel(sph::SphIntegrate, Index, Real*);

template <class F>
__global__ void forKernel(F f, Index n) {
  const Index i = static_cast<Index>(blockIdx.x * blockDim.x + threadIdx.x);
  if (i < n) f(i);
}

template <class F>
__global__ void minLocKernel(F f, Index n, ValLoc<Real>* out) {
  const Index i = static_cast<Index>(blockIdx.x * blockDim.x + threadIdx.x);
  ValLoc<Real> acc{1e300, -1};
  if (i < n) f(i, acc);
  if (acc.loc >= 0) *out = acc;
}

template __global__ void forKernel(sph::FillListBlocks, Index);
template __global__ void forKernel(sph::KeepClosest, Index);
template __global__ void forKernel(sph::SphMidStep, Index);
template __global__ void forKernel(sph::SphGradient, Index);
template __global__ void forKernel(sph::SphMaterial<materials::J2PlasticModel>, Index);
template __global__ void forKernel(sph::SphMaterial<materials::SoilModel>, Index);
template __global__ void forKernel(sph::SphMaterial<materials::HighExplosiveModel>, Index);
template __global__ void forKernel(sph::SphGradientMaterial<materials::J2PlasticModel>, Index);
template __global__ void forKernel(sph::SphGradientMaterial<std::monostate>, Index);
template __global__ void minLocKernel(sph::SphForce, Index, ValLoc<Real>*);
template __global__ void forKernel(contact::CountCandidates, Index);
template __global__ void forKernel(contact::FillCandidates, Index);
template __global__ void minLocKernel(contact::PenaltyForce, Index, ValLoc<Real>*);
template __global__ void forKernel(contact::CountSlavesBySegment, Index);
template __global__ void forKernel(contact::FillSlavesBySegment, Index);
template __global__ void forKernel(contact::SortBucket, Index);
template __global__ void forKernel(contact::ApplySlaveForces, Index);
template __global__ void forKernel(contact::GatherMasterForces, Index);

template <class F, class T>
__global__ void accumulateKernel(F f, Index n, T* out) {
  const Index i = static_cast<Index>(blockIdx.x * blockDim.x + threadIdx.x);
  T acc{};
  if (i < n) f(i, acc);
  if (i == 0) *out = acc;
}
template __global__ void accumulateKernel(contact::SumPassTotals, Index, contact::PassTotals*);

}  // namespace ejecta::guard
