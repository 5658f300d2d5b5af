# Conformance in CI (docs/ci.md): run every scenario on all five engines, keep a history of the
# runs, compare each run with the last good one, publish a dashboard, and fail on a verdict over
# budget or a regression. The history and the last good archive live in the Actions cache.
name: conformance

on:
  push:
    branches: [main]
  pull_request:
  # Weekly, so that a new engine release that changes the results is noticed even when the code
  # does not change (pip installs the newest engines that pyproject.toml allows).
  schedule:
    - cron: "17 4 * * 1"
  workflow_dispatch:
    inputs:
      rebaseline:
        description: "Accept this run as the new baseline (after an intended change): skip the comparison and promote the run if conform passes"
        type: boolean
        default: false

# Least privilege: the jobs that need more ask for it themselves.
permissions:
  contents: read

# One run per branch or pull request at a time, so that two runs never write the history at once.
# On main a running run is not cancelled; GitHub keeps at most one run waiting per group, and a
# newer push replaces the waiting one, so a burst of pushes records the first and the last. A
# pull request's newer push cancels its older run.
concurrency:
  group: conformance-${{ github.ref }}
  cancel-in-progress: ${{ github.event_name == 'pull_request' }}

jobs:
  conformance:
    name: conformance (all engines)
    runs-on: ubuntu-latest
    timeout-minutes: 90
    permissions:
      contents: read
      checks: write  # the JUnit report action publishes a check run
    outputs:
      site: ${{ steps.site.outputs.made }}
    defaults:
      run:
        shell: bash  # bash -eo pipefail: a failing command fails its step
    steps:
      # The code under test; no credentials are left in .git/config.
      - name: Check out
        uses: actions/checkout@v5
        with:
          persist-credentials: false

      # The project requires Python >= 3.11; pip's download cache is keyed by pyproject.toml.
      - name: Set up Python 3.11
        uses: actions/setup-python@v6
        with:
          python-version: "3.11"
          cache: pip
          cache-dependency-path: pyproject.toml

      # The package with every engine (MuJoCo, Drake, DART, PyBullet, OpenSim) and Plotly.
      - name: Install interchange with all engines
        run: |
          python -m pip install --upgrade pip
          python -m pip install ".[all]"

      # The history store (history/index.jsonl, history/trajectories/RUN.json). Caches are
      # immutable, so each run saves under a new key; the prefix in restore-keys finds the newest
      # one (a pull request finds its own, else main's). None found: a new history starts.
      - name: Restore the history store
        uses: actions/cache/restore@v5
        with:
          path: history
          key: conformance-history-${{ runner.os }}-${{ github.run_id }}-${{ github.run_attempt }}
          restore-keys: conformance-history-${{ runner.os }}-

      # The last good archive, baseline/last-good.mcap: saved only by a main run that passed (see
      # "Promote" below), so a pull request is compared with main's last good run.
      - name: Restore the last good archive
        uses: actions/cache/restore@v5
        with:
          path: baseline
          key: conformance-baseline-${{ runner.os }}-${{ github.run_id }}-${{ github.run_attempt }}
          restore-keys: conformance-baseline-${{ runner.os }}-

      # Every scenario on all five engines; a missing engine is an error (exit 2), not a skip.
      # The exit code is recorded instead of failing the step, so that the history, the
      # comparison and the dashboard are still made for a failing run; the last step fails the
      # job. The wall times go to timings.json, not into the (byte-deterministic) archive.
      - name: Run conformance (interchange conform)
        id: conform
        env:
          # the commit under test: a pull request's head, not the merge commit GitHub builds
          REVISION: ${{ github.event.pull_request.head.sha || github.sha }}
        run: |
          status=0
          interchange conform --backends all --require-backends all --archive run.mcap \
            --junit conform-junit.xml --timings timings.json --revision "${REVISION}" \
            || status=$?
          echo "exit=${status}" >> "$GITHUB_OUTPUT"
          echo "interchange conform exited ${status}"

      # Append this run (verdicts, wall times, revision, engine versions) to the history store,
      # whatever its verdict. Skipped only when conform wrote no archive (a usage error, exit 2).
      # A run that crashed or was interrupted leaves an archive but no timings.json: it is added
      # without wall times. A rebaseline marks the run accepted, so that the dashboard, like
      # the promotion below, takes it as the new baseline.
      - name: Add the run to the history (interchange history add)
        id: history
        if: ${{ !cancelled() && steps.conform.outcome == 'success' && hashFiles('run.mcap') != '' }}
        env:
          REBASELINE: ${{ inputs.rebaseline }}
        run: |
          options=()
          if [ -f timings.json ]; then options+=(--timings timings.json); fi
          if [ "${REBASELINE}" = "true" ]; then options+=(--accept); fi
          interchange history add run.mcap --store history/ "${options[@]}"

      # Save the grown history under this run's key (a pull request's copy stays in its own
      # scope, so main's history holds only main's runs).
      - name: Save the history store
        if: ${{ !cancelled() && steps.history.outcome == 'success' }}
        uses: actions/cache/save@v5
        with:
          path: history
          key: conformance-history-${{ runner.os }}-${{ github.run_id }}-${{ github.run_attempt }}

      # With no baseline (the first run, or the cache was evicted) there is nothing to compare.
      - name: Note a missing baseline
        if: ${{ !cancelled() && hashFiles('baseline/last-good.mcap') == '' }}
        run: |
          echo "::notice title=No baseline::no baseline/last-good.mcap in the cache: the comparison is skipped"

      # What moved since the last good run, judged against the regression budgets. Skipped when
      # there is no baseline, or when a rebaseline was asked for (the change is intended).
      - name: Compare with the last good run (interchange compare)
        id: compare
        if: >-
          ${{ !cancelled() && hashFiles('run.mcap') != ''
          && hashFiles('baseline/last-good.mcap') != '' && !inputs.rebaseline }}
        run: |
          status=0
          interchange compare baseline/last-good.mcap run.mcap --junit compare-junit.xml \
            || status=$?
          echo "exit=${status}" >> "$GITHUB_OUTPUT"
          echo "interchange compare exited ${status}"

      # The static dashboard (self-contained: nothing is fetched when it is viewed).
      - name: Build the dashboard (interchange dashboard)
        id: dashboard
        if: ${{ !cancelled() && hashFiles('history/index.jsonl') != '' }}
        run: |
          interchange dashboard --store history -o site

      # The verdicts and the comparison as a check run with annotations and a job summary. A pull
      # request from a fork gets a read-only token, so there it only annotates.
      - name: Publish the JUnit reports
        if: ${{ !cancelled() && hashFiles('conform-junit.xml') != '' }}
        uses: mikepenz/action-junit-report@v6
        with:
          report_paths: "*-junit.xml"
          check_name: conformance verdicts
          annotate_only: ${{ github.event_name == 'pull_request' && github.event.pull_request.head.repo.full_name != github.repository }}
          require_tests: true
          fail_on_failure: false  # the last step decides, after everything is uploaded
          detailed_summary: true

      # The JUnit files themselves, for other tools.
      - name: Upload the JUnit reports
        if: ${{ !cancelled() }}
        uses: actions/upload-artifact@v6
        with:
          name: junit
          path: |
            conform-junit.xml
            compare-junit.xml
          if-no-files-found: ignore

      # The archive: open it with interchange archive info/export or in Foxglove, or compare a
      # local run with it. timings.json goes with it for interchange history add.
      - name: Upload the archive
        if: ${{ !cancelled() }}
        uses: actions/upload-artifact@v6
        with:
          name: run-archive
          path: |
            run.mcap
            timings.json
          if-no-files-found: ignore

      # A copy of the history store outside the cache, which GitHub may evict (docs/ci.md).
      - name: Upload the history store
        if: ${{ !cancelled() && hashFiles('history/index.jsonl') != '' }}
        uses: actions/upload-artifact@v6
        with:
          name: history
          path: history

      # The dashboard as a downloadable artifact, for pull requests too.
      - name: Upload the dashboard
        if: ${{ !cancelled() && steps.dashboard.outcome == 'success' }}
        uses: actions/upload-artifact@v6
        with:
          name: dashboard
          path: site

      # On main only: the dashboard as the Pages artifact that the deploy job publishes.
      - name: Upload the dashboard for GitHub Pages
        if: ${{ !cancelled() && steps.dashboard.outcome == 'success' && github.ref == 'refs/heads/main' }}
        uses: actions/upload-pages-artifact@v5
        with:
          path: site

      # Tell the deploy job that there is a site to publish (this job may still fail below).
      - name: Record that the Pages artifact exists
        id: site
        if: ${{ !cancelled() && steps.dashboard.outcome == 'success' && github.ref == 'refs/heads/main' }}
        run: |
          echo "made=true" >> "$GITHUB_OUTPUT"

      # On main only: this run becomes the last good one when conform passed and the comparison
      # passed or had no baseline to compare with, or when a rebaseline was asked for and conform
      # passed (a rebaseline accepts a change against the last run, never a verdict over budget).
      - name: Promote the run to the last good archive
        id: promote
        if: ${{ !cancelled() && github.ref == 'refs/heads/main' && hashFiles('run.mcap') != '' }}
        env:
          CONFORM_EXIT: ${{ steps.conform.outputs.exit }}
          COMPARE_EXIT: ${{ steps.compare.outputs.exit }}
          REBASELINE: ${{ inputs.rebaseline }}
        run: |
          if [ "${CONFORM_EXIT}" = "0" ] && { [ "${REBASELINE}" = "true" ] || [ "${COMPARE_EXIT:-0}" = "0" ]; }; then
            mkdir -p baseline
            cp run.mcap baseline/last-good.mcap
            echo "promoted=true" >> "$GITHUB_OUTPUT"
            echo "run.mcap is the new baseline"
          else
            echo "not promoted (conform exit ${CONFORM_EXIT:-none}, compare exit ${COMPARE_EXIT:-skipped})"
          fi

      # Save the promoted baseline under a new key; the next run's restore finds it as the newest.
      - name: Save the last good archive
        if: ${{ !cancelled() && steps.promote.outputs.promoted == 'true' }}
        uses: actions/cache/save@v5
        with:
          path: baseline
          key: conformance-baseline-${{ runner.os }}-${{ github.run_id }}-${{ github.run_attempt }}

      # Everything is recorded and uploaded: now fail the job if conform or compare failed.
      - name: Fail on a verdict over budget or a regression
        if: ${{ !cancelled() && steps.conform.outcome == 'success' }}
        env:
          CONFORM_EXIT: ${{ steps.conform.outputs.exit }}
          COMPARE_EXIT: ${{ steps.compare.outputs.exit }}
        run: |
          failed=0
          if [ "${CONFORM_EXIT}" != "0" ]; then
            echo "::error title=conform::interchange conform exited ${CONFORM_EXIT} (1: a verdict over budget or failed; 2: usage, e.g. a missing engine)"
            failed=1
          fi
          if [ -n "${COMPARE_EXIT}" ] && [ "${COMPARE_EXIT}" != "0" ]; then
            echo "::error title=compare::interchange compare exited ${COMPARE_EXIT} (1: a regression against the last good run; 2: usage)"
            failed=1
          fi
          exit "${failed}"

  # Publish the dashboard on GitHub Pages (Settings > Pages > Source: GitHub Actions). Main only,
  # and also when the conformance job failed: a failing run is when the dashboard matters most.
  deploy-pages:
    name: publish the dashboard
    needs: conformance
    if: ${{ !cancelled() && github.ref == 'refs/heads/main' && needs.conformance.outputs.site == 'true' }}
    runs-on: ubuntu-latest
    timeout-minutes: 10
    permissions:
      pages: write     # deploy to Pages
      id-token: write  # prove the deployment comes from this workflow
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      # Publishes the github-pages artifact that the conformance job uploaded.
      - name: Deploy to GitHub Pages
        id: deployment
        uses: actions/deploy-pages@v5
