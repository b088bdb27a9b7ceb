# A skelarm sweep on GitHub Actions: 4 matrix jobs run one shard each and upload it as an
# artifact, then one merge job downloads them all, merges them into one report, writes it to
# the run's summary page, uploads it and publishes its junit.xml as a check.
# To use it, copy this file to .github/workflows/sweep-matrix.yml (deploy/README.md).
name: sweep-matrix

on:
  workflow_dispatch:
    inputs:
      scenario:
        description: scenario TOML, relative to the repository
        default: scenarios/reach.toml
      sweep:
        description: separate [sweep] file (empty = the scenario's own [sweep] table)
        default: scenarios/sweeps/gains.toml
      allow_missing:
        description: merge the shards that succeeded even if one failed (--allow-missing)
        type: boolean
        default: false

permissions:
  contents: read  # actions/checkout
  checks: write   # mikepenz/action-junit-report creates a check run from junit.xml

defaults:
  run:
    shell: bash   # bash -eo pipefail in the debian:12 container, not sh

env:
  # Inputs are empty on other triggers: the same defaults.
  SCENARIO: ${{ inputs.scenario || 'scenarios/reach.toml' }}
  SWEEP: ${{ inputs.sweep || 'scenarios/sweeps/gains.toml' }}

jobs:
  sweep:
    runs-on: ubuntu-latest
    container: debian:12          # the README's set-up is for Debian 12, as root
    strategy:
      fail-fast: false            # one failing shard does not cancel the others
      matrix:
        shard: [0, 1, 2, 3]       # 4 shards: the N of --shard I/4 below must be this length
    steps:
      - uses: actions/checkout@v4

      - name: Build skelarm (README "Set up and run", without running it)
        run: |
          apt-get update
          xargs -a .ci/debian-packages.txt apt-get install -y --no-install-recommends
          cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
          cmake --build build -j2 --target skelarm

      - name: Run shard ${{ matrix.shard }} of 4
        # Exit code 1 = every run finished, some failed a threshold: a result the merge reports,
        # so the shard still uploads and succeeds. 2, 3, 4, 130, 143 fail the job.
        run: |
          args=(sweep "$SCENARIO" --shard "${{ matrix.shard }}/4" --out "shard-${{ matrix.shard }}"
                --jobs 2 --no-render --quiet)
          if [ -n "$SWEEP" ]; then args+=(--sweep "$SWEEP"); fi
          rc=0
          ./build/tools/skelarm "${args[@]}" || rc=$?
          [ "$rc" -le 1 ]

      - name: Upload shard ${{ matrix.shard }}
        uses: actions/upload-artifact@v4
        with:
          name: shard-${{ matrix.shard }}     # unique per shard (v4 artifacts are immutable)
          path: shard-${{ matrix.shard }}     # its run folders and shard-I-of-4.json
          include-hidden-files: true          # keep skelarm's .skelarm-run / .skelarm-batch markers
          if-no-files-found: error
          overwrite: true                     # a re-run shard replaces its own artifact
          retention-days: 7

  merge:
    needs: sweep
    # Run even when a shard failed, so the report names the missing runs (and with
    # allow_missing merges the rest); skip only when the workflow was cancelled.
    if: ${{ !cancelled() }}
    runs-on: ubuntu-latest
    container: debian:12
    steps:
      - uses: actions/checkout@v4

      - name: Build skelarm
        run: |
          apt-get update
          xargs -a .ci/debian-packages.txt apt-get install -y --no-install-recommends
          cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
          cmake --build build -j2 --target skelarm

      - name: Download the shards
        uses: actions/download-artifact@v4
        with:
          pattern: shard-*        # every shard's artifact...
          path: .                 # ...each into ./<artifact name>/ (no merge-multiple): shard-0/ …

      - name: Merge
        env:
          ALLOW_MISSING: ${{ inputs.allow_missing }}
        run: |
          ls -d shard-*/ || true
          args=(merge shard-* --out merged)
          if [ "$ALLOW_MISSING" = true ]; then args+=(--allow-missing); fi
          ./build/tools/skelarm "${args[@]}"

      - name: Summary
        if: ${{ !cancelled() }}
        run: |
          if [ -f merged/summary.md ]; then cat merged/summary.md >> "$GITHUB_STEP_SUMMARY"; fi

      - name: Upload the merged report
        if: ${{ !cancelled() }}
        uses: actions/upload-artifact@v4
        with:
          name: sweep-merged
          path: merged            # index.html, summary.json, junit.xml, summary.md
          include-hidden-files: true
          if-no-files-found: warn
          overwrite: true

      - name: Publish junit.xml
        if: ${{ !cancelled() }}
        uses: mikepenz/action-junit-report@v5
        with:
          report_paths: merged/junit.xml
          check_name: skelarm sweep
          require_tests: false    # a failed merge writes none; the Merge step already failed
