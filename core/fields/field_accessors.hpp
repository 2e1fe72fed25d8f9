/// \file
/// EJECTA_FIELD(name, member, type): the mutable and const accessor pair of one state array,
/// shared by the state classes (HexState, ParticleState).
#pragma once

#define EJECTA_FIELD(name, member, type) \
  Array<type>& name() {                  \
    return member;                       \
  }                                      \
  const Array<type>& name() const {      \
    return member;                       \
  }
