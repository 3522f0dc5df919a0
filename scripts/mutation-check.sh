#!/usr/bin/env bash
# Mutation check: does the fast test suite catch known faults? Each fault of the list below is
# applied alone to a scratch copy of the source (an exact line replaced by sed), the test
# binaries are rebuilt, the fast suite (ctest -LE long) is run, and the fault is reported as
# caught (with the number of failing tests) or SURVIVED. The working tree is never touched.
#
#   scripts/mutation-check.sh [-j N] [--only NAME[,NAME...]] [--skip NAME[,NAME...]]
#                             [--first-failure] [--list] [--no-baseline]
#
#   -j N             build and test jobs (default 2)
#   --only LIST      run only the named faults
#   --skip LIST      run every fault but the named ones
#   --first-failure  stop a fault's suite at its first failing test (reported as "caught by 1+
#                    tests"): the table then says which faults are caught, not by how many tests
#   --list           print the faults and exit
#   --no-baseline    skip the run of the unmodified suite (it must pass for the table to mean anything)
#
# The scratch copy and its build live in $TANGLE_MUTATION_DIR (default /tmp/tangle-mutation) and
# are reused by the next run, so only the first build is a full one. Not part of the default
# suite: it runs the suite once per fault.
set -euo pipefail

jobs=2
only=""
skip=""
stop_on_failure=""
list=0
baseline=1
while [ $# -gt 0 ]; do
  case "$1" in
    -j) jobs="$2"; shift 2 ;;
    -j*) jobs="${1#-j}"; shift ;;
    --only) only="$2"; shift 2 ;;
    --skip) skip="$2"; shift 2 ;;
    --first-failure) stop_on_failure="--stop-on-failure"; shift ;;
    --list) list=1; shift ;;
    --no-baseline) baseline=0; shift ;;
    -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
    *) echo "mutation-check: unknown argument '$1'" >&2; exit 2 ;;
  esac
done

# name | file | exact text of the line's part to replace | replacement   (one line each; a fault
# of several lines is several rows of the same name, applied together)
faults() {
  cat <<'EOF'
shear-modulus-E-over-1+nu|src/build/bond_reference.cpp|G = material.shear_modulus()|G = material.young_modulus / (1 + material.poisson_ratio)
bending-with-G|src/build/bond_reference.cpp|s.EI1 = E * section.inertia_e1();|s.EI1 = G * section.inertia_e1();
inertia-axes-swapped|src/scene/section.cpp|return width * std::pow(thickness, 3) / 12;|return thickness * std::pow(width, 3) / 12;
inertia-over-6|src/scene/section.cpp|return thickness * std::pow(width, 3) / 12;|return thickness * std::pow(width, 3) / 6;
torsion-rectangle-0.21-to-0.3|src/scene/section.cpp|(1.0 / 3.0 - 0.21 * r *|(1.0 / 3.0 - 0.3 * r *
torsion-circle-polar-halved|src/scene/section.cpp|if (kind == Kind::Circle) return kPi * std::pow(diameter, 4) / 32;|if (kind == Kind::Circle) return kPi * std::pow(diameter, 4) / 64;
plastic-modulus-elastic|src/scene/section.cpp|return width * thickness * thickness / 4;|return width * thickness * thickness / 6;
hertz-exponent-1.4|models/normal_laws/hertz.cpp|return 0.4 * K_n * delta * delta * std::sqrt(delta / d_eff); };|return K_n * std::pow(delta, 2.4) / (2.4 * std::sqrt(d_eff)); };
hertz-exponent-1.4|models/normal_laws/hertz.cpp|return K_n * delta * std::sqrt(delta / d_eff); };|return K_n * std::pow(delta, 1.4) / std::sqrt(d_eff); };
hertz-exponent-1.4|models/normal_laws/hertz.cpp|k.stiffness = [](double K_n, double delta, double d_eff) { return 1.5 * K_n * std::sqrt(delta / d_eff); };|k.stiffness = [](double K_n, double delta, double d_eff) { return 1.4 * K_n * std::pow(delta, 0.4) / std::sqrt(d_eff); };
effective-diameter-smaller-sphere|models/contact_normal.hpp|return 4 * r_a * r_b / (r_a + r_b);|return 2 * std::min(r_a, r_b);
friction-cap-explicit-2mu|models/friction.cpp|const double cap = law.mu * Fn;|const double cap = 2 * law.mu * Fn;
friction-cap-quasistatic-2mu|models/friction.cpp|if (s >= T(xc + h)) return T(law.mu * Fn);|if (s >= T(xc + h)) return T(2 * law.mu * Fn);
restitution-without-ln-squared|models/damping.cpp|return -l / std::sqrt(M_PI * M_PI + l * l);|return -l / M_PI;
hertz-damping-without-root-5-6|models/normal_laws/hertz.cpp|return 2 * std::sqrt(5.0 / 6.0) * beta|return 2 * beta
bond-twist-term-dropped|models/bond.cpp|T(b.k_t) * ct * b.t.cast<T>();|T(0) * ct * b.t.cast<T>();
bond-twist-term-dropped|models/bond.cpp|T(b.k_b2) * c2 * c2 + T(b.k_t) * ct * ct) + dissipation;|T(b.k_b2) * c2 * c2 + T(0) * ct * ct) + dissipation;
bond-shear-coupling-dropped|models/bond.cpp|g.w = g.n - 0.5 * (g.ai + g.aj);|g.w = g.n - 0.5 * (g.n + g.n);
left-perturbation-correction-sign|models/stencil.hpp|h.template block<3, 3>(D * s + R, D * s + R) += 0.5 * skew(gt);|h.template block<3, 3>(D * s + R, D * s + R) -= 0.5 * skew(gt);
kinsol-jacobian-correction-sign|solvers/kinsol_solver.cpp|const Eigen::Matrix3d C = -0.5 * skew3(g.segment<3>(k));|const Eigen::Matrix3d C = 0.5 * skew3(g.segment<3>(k));
bond-hessian-coupling-sign|models/bond.cpp|h.block<3, 3>(0, 3) = -hdi;|h.block<3, 3>(0, 3) = hdi;
sphere-mass-whole-bond|src/build/builder.cpp|tributary[k] += 0.5 * len;|tributary[k] += len;
stable-step-without-shear-coupling|solvers/explicit_solver.cpp|const double k_rot = std::max({b.k_b1, b.k_b2, b.k_t}) + 0.25 * b.k_s * b.r0 * b.r0;|const double k_rot = std::max({b.k_b1, b.k_b2, b.k_t});
verlet-half-kicks-0.6-dt|solvers/explicit_solver.cpp|const double h = 0.5 * dt_;|const double h = 0.6 * dt_;
overlap-limit-doubled|protocols/run.cpp|if (overlap > limit * d_min)|if (overlap > 2 * limit * d_min)
csv-written-in-place|src/io/atomic_file.cpp|const std::string tmp = path + ".tmp";|const std::string tmp = path;
wall-effective-diameter-d|models/boundary.hpp|double effective_diameter(double r) const override { return 4 * r; }|double effective_diameter(double r) const override { return 2 * r; }
tangential-stiffness-half-K_n|models/model.cpp|friction_.k_t = spec.tangential_ratio * spec.normal_stiffness;|friction_.k_t = 0.5 * spec.normal_stiffness;
mass-scale-not-on-inertia|solvers/explicit_solver.cpp|for (double& j : spheres.inertia) j *= factor;|for (double& j : spheres.inertia) j *= 1;
friction-spring-not-turned|models/friction.cpp|Vec3 s = minimal_rotation(xi, n_old, n_new);|Vec3 s = minimal_rotation(xi, n_old, n_old);
pair-force-whole-sum|protocols/pair_test.cpp|return 0.5 * (path.reaction(kClampC).x() - path.reaction(kClampA).x());|return 1.0 * (path.reaction(kClampC).x() - path.reaction(kClampA).x());
EOF
}

names() { faults | cut -d'|' -f1 | awk '!seen[$0]++'; }

if [ "$list" = 1 ]; then names; exit 0; fi

root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
scratch=${TANGLE_MUTATION_DIR:-/tmp/tangle-mutation}
src="$scratch/src"
build="$scratch/build"
targets="tangle test_core test_analysis test_models test_solvers test_validation test_app"
mkdir -p "$src" "$build"

# The scratch copy: the source as it is in the working tree. Only a file whose content differs
# from the last copy is replaced, with a fresh modification time, so a reused build rebuilds
# exactly what changed (a file's own time may be older than the last build's objects).
update_scratch_copy() {
  local staging="$scratch/staging"
  rm -rf "$staging" && mkdir -p "$staging"
  tar -C "$root" --exclude=./build --exclude=./.git -cf - . | tar -C "$staging" -xf -
  (cd "$staging" && find . -type f) | while read -r f; do
    if ! cmp -s "$staging/$f" "$src/$f"; then
      mkdir -p "$(dirname "$src/$f")"
      cp "$staging/$f" "$src/$f"
    fi
  done
  # Files the tree no longer has, and the saved originals of an interrupted run, go.
  (cd "$src" && find . -type f) | while read -r f; do
    [ -e "$staging/$f" ] || rm -f "$src/$f"
  done
  rm -rf "$staging"
}
update_scratch_copy

log="$scratch/log"
mkdir -p "$log"
echo "mutation-check: building $src in $build (logs in $log)"
cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release > "$log/configure.txt" 2>&1
build_targets() { cmake --build "$build" -j"$jobs" --target $targets > "$1" 2>&1; }

# Runs the fast suite; prints the number of failing tests.
failing_tests() {
  (cd "$build" && ctest -LE long -j"$jobs" --timeout 600 $stop_on_failure > "$1" 2>&1) || true
  if grep -q "100% tests passed" "$1"; then echo 0; return; fi
  local n
  n=$(sed -n 's/.*tests passed, \([0-9]*\) tests failed out of.*/\1/p' "$1" | tail -1)
  if [ -n "$stop_on_failure" ]; then echo "${n:-1}+"; else echo "$n"; fi
}

if ! build_targets "$log/build-baseline.txt"; then
  echo "mutation-check: the unmodified source does not build, see $log/build-baseline.txt" >&2
  exit 1
fi
if [ "$baseline" = 1 ]; then
  n=$(failing_tests "$log/ctest-baseline.txt")
  if [ "${n:-1}" != 0 ]; then
    echo "mutation-check: $n tests fail without a fault, see $log/ctest-baseline.txt" >&2
    exit 1
  fi
  echo "mutation-check: the unmodified suite passes"
fi

escape_pattern() { printf '%s' "$1" | sed -e 's/[]\/$*.^[|]/\\&/g'; }
escape_replacement() { printf '%s' "$1" | sed -e 's/[\/&|]/\\&/g'; }

results=()
survivors=0
for name in $(names); do
  if [ -n "$only" ] && ! printf ',%s,' "$only" | grep -qF ",$name,"; then continue; fi
  if [ -n "$skip" ] && printf ',%s,' "$skip" | grep -qF ",$name,"; then continue; fi
  files=()
  applied=1
  while IFS='|' read -r fname file from to; do
    [ "$fname" = "$name" ] || continue
    target="$src/$file"
    if [ "$(grep -cF -- "$from" "$target" || true)" != 1 ]; then
      echo "mutation-check: $name: the text to replace is not exactly once in $file: $from" >&2
      applied=0
      continue
    fi
    if [ ! -e "$target.orig" ]; then  # a file of several rows is saved and restored once
      cp -p "$target" "$target.orig"
      files+=("$target")
    fi
    sed -i "s|$(escape_pattern "$from")|$(escape_replacement "$to")|" "$target"
  done < <(faults)
  if [ "$applied" = 1 ]; then
    echo "mutation-check: $name"
    if ! build_targets "$log/build-$name.txt"; then
      result="does not build (see $log/build-$name.txt)"
    else
      n=$(failing_tests "$log/ctest-$name.txt")
      if [ "${n:-0}" = 0 ]; then
        result="SURVIVED"
        survivors=$((survivors + 1))
      else
        result="caught by $n tests"
      fi
    fi
  else
    result="not applied (source changed?)"
  fi
  # Restore with a fresh modification time, so the next build recompiles the file.
  for f in "${files[@]}"; do
    mv "$f.orig" "$f"
    touch "$f"
  done
  results+=("$name|$result")
  echo "  -> $result"
done

echo
printf '| %-40s | %s |\n' "fault" "result"
printf '|%s|%s|\n' "------------------------------------------" "----------------------------"
for r in "${results[@]}"; do printf '| %-40s | %s |\n' "${r%%|*}" "${r#*|}"; done
echo
echo "mutation-check: ${#results[@]} faults, $survivors survived (failing tests of each: $log/ctest-NAME.txt)"
build_targets "$log/build-restored.txt" || true
