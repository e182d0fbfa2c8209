#pragma once
/// \file instantiate.hpp
/// Compile the controller of a system once (docs/adding-a-robot.md, "Compile time").
/// OnManifoldMpc is a header template: every translation unit that uses OnManifoldMpc<MySystem>
/// would compile it, its QP solvers and its Jacobian paths again (tens of seconds). Instead, in
/// the header that declares your system:
///
///   #include "ommpc/mpc/instantiate.hpp"
///   struct MySystem { ... };
///   OMMPC_DECLARE(MySystem);        // the other translation units link the one copy
///
/// and in exactly one .cpp of yours:
///
///   #include "my_system.hpp"
///   OMMPC_INSTANTIATE(MySystem);    // the one copy
///
/// Then editing the loop around the controller recompiles only the loop. Both macros take the
/// system type (a name with commas needs parentheses: OMMPC_DECLARE((Pair<A, B>))).
#include "ommpc/mpc/controller.hpp"

#define OMMPC_DECLARE(...) extern template class ::ommpc::OnManifoldMpc<__VA_ARGS__>
#define OMMPC_INSTANTIATE(...) template class ::ommpc::OnManifoldMpc<__VA_ARGS__>
