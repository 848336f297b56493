# Shared set-up for scripts/test, scripts/build and friends. Source it; do not run it.
#
#   source "$(dirname "$0")/_venv.sh"      # also cd's to the repo root
#   tam_ensure_venv .venv requirements.txt
#
# A venv is (re)built only when its stamp differs from the hash of its lock file plus this
# helper, so the second run of any script starts in seconds.

# The repo root, whatever directory the caller ran from.
TAM_REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$TAM_REPO_ROOT" || exit 1

# Prints a Python 3.11 interpreter: Blender 4.5 and 5.0 (and their bpy wheels) are built for 3.11 only.
tam_find_python() {
    local candidate
    for candidate in "${TAM_PYTHON:-}" python3.11 python3 python; do
        [[ -n "$candidate" ]] || continue
        command -v "$candidate" >/dev/null 2>&1 || continue
        if "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
            command -v "$candidate"
            return 0
        fi
    done
    echo "error: Python 3.11 not found (bpy wheels exist for 3.11 only); set TAM_PYTHON=/path/to/python3.11" >&2
    return 1
}

# tam_ensure_venv VENV_DIR LOCK_FILE: make VENV_DIR hold exactly the pins of LOCK_FILE.
tam_ensure_venv() {
    local venv="$1" lock="$2" lockfile
    _tam_venv_is_current "$venv" "$lock" && return 0
    # Several people share one working tree: serialise builds of the same venv.
    lockfile="${TMPDIR:-/tmp}/tam-venv-$(printf '%s' "$TAM_REPO_ROOT/$venv" | sha256sum | cut -c1-16).lock"
    if command -v flock >/dev/null 2>&1; then
        (flock 9 && _tam_build_venv "$venv" "$lock") 9>"$lockfile"
    else
        _tam_build_venv "$venv" "$lock"
    fi
}

_tam_venv_want() {
    cat "$2" "$TAM_REPO_ROOT/scripts/_venv.sh" | sha256sum | cut -d' ' -f1
}

# The stamp matches and the interpreter still runs (its base Python may have moved).
_tam_venv_is_current() {
    [[ -f "$1/.tam-stamp" && "$(cat "$1/.tam-stamp")" == "$(_tam_venv_want "$1" "$2")" ]] \
        && "$1/bin/python" -c '' 2>/dev/null
}

_tam_build_venv() {
    local venv="$1" lock="$2" python
    _tam_venv_is_current "$venv" "$lock" && return 0  # someone else built it while we waited
    # Build afresh rather than upgrade in place, so packages dropped from the lock do not linger.
    python="$(tam_find_python)" || return 1
    echo "setting up $venv from $lock with $python (first time: downloads about 400 MB, installs about 1 GB)" >&2
    rm -rf "$venv"
    "$python" -m venv "$venv" || {
        echo "error: '$python -m venv' failed (on Debian: apt-get install python3.11-venv)" >&2
        return 1
    }
    # -qq: hide pip's warnings about unreachable extra indexes some machines configure.
    "$venv/bin/python" -m pip install -qq --disable-pip-version-check -r "$lock" || {
        echo "error: installing $lock into $venv failed" >&2
        return 1
    }
    _tam_venv_want "$venv" "$lock" >"$venv/.tam-stamp"
}
