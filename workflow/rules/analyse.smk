# Sensitivity indices, figures and the study report.


# the landing page of `snakemake --report report.html`: the study's conclusions (its
# Markdown report, rule conclusions), then the job graph
report: "../report/workflow.rst"


rule indices:
    input:
        runs=f"{RESULTS}/{{track}}/runs.nc",
        samples=f"{RESULTS}/samples.nc",
    output:
        nc=f"{RESULTS}/{{track}}/indices.nc",
        csv=f"{RESULTS}/{{track}}/indices.csv",
    log:
        f"{LOGS}/indices/{{track}}.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        outputs=STUDY["outputs"],
        analysis=STUDY["analysis"],
    script:
        "../scripts/indices.py"


rule field:
    input:
        runs=f"{RESULTS}/{{track}}/runs.nc",
        samples=f"{RESULTS}/samples.nc",
        track=f"{RESULTS}/{{track}}/track.nc",
    output:
        nc=f"{RESULTS}/{{track}}/field.nc",
        csv=f"{RESULTS}/{{track}}/segments.csv",
    log:
        f"{LOGS}/field/{{track}}.log",
    wildcard_constraints:
        track=one_of(LOCAL_TRACKS),
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=4000,
        runtime=20,
    params:
        analysis=STUDY["analysis"],
        field=STUDY["field"],
    script:
        "../scripts/field.py"


# A geographic track's field job also writes its RFC 7946 GeoJSON (segments.geojson: WGS84
# lon/lat, one LineString per segment and rail; docs/field.md) from the Dataset it has just
# computed: one job, and one start-up of Python, xarray and pyproj, fewer per track than a
# job of its own (docs/performance.md).  A track in local metres has no GeoJSON: its
# segments.csv holds the local x/y.
rule field_geojson:
    input:
        runs=f"{RESULTS}/{{track}}/runs.nc",
        samples=f"{RESULTS}/samples.nc",
        track=f"{RESULTS}/{{track}}/track.nc",
    output:
        nc=f"{RESULTS}/{{track}}/field.nc",
        csv=f"{RESULTS}/{{track}}/segments.csv",
        geojson=f"{RESULTS}/{{track}}/segments.geojson",
    log:
        f"{LOGS}/field/{{track}}.log",
    wildcard_constraints:
        track=one_of(GEOGRAPHIC),
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=4000,
        runtime=20,
    params:
        analysis=STUDY["analysis"],
        field=STUDY["field"],
        origin=lambda wildcards: TRACK_ORIGIN.get(wildcards.track),
    script:
        "../scripts/field.py"


rule figures:
    input:
        runs=f"{RESULTS}/{{track}}/runs.nc",
        indices=f"{RESULTS}/{{track}}/indices.nc",
        field=f"{RESULTS}/{{track}}/field.nc",
        track=f"{RESULTS}/{{track}}/track.nc",
    output:
        indices=study_figure("indices", "../report/indices.rst", "Sensitivity indices"),
        convergence=study_figure(
            "convergence", "../report/convergence.rst", "Convergence"
        ),
        scatter=study_figure("scatter", "../report/scatter.rst", "Scatter plots"),
        profiles=study_figure("profiles", "../report/profiles.rst", "Damage profiles"),
        validity=study_figure("validity", "../report/validity.rst", "Validity"),
        speed=study_figure("speed", "../report/speed.rst", "Speed profile"),
        map_damage=study_figure("map-damage", "../report/maps.rst", "Maps"),
        map_dominant=study_figure("map-dominant", "../report/maps.rst", "Maps"),
        along_track=study_figure(
            "along-track", "../report/along-track.rst", "Along the rail"
        ),
        svg=expand(
            f"{REPORTS}/{NAME}/{{{{track}}}}-{{fig}}.{{ext}}",
            fig=FIGURES + FIELD_FIGURES,
            ext=FIGURE_FORMATS[1:],
        ),
    log:
        f"{LOGS}/figures/{{track}}.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        outputs=STUDY["outputs"],
        svg=STUDY["figures"]["svg"],
        fixed=STUDY["fixed"],
        model=STUDY["model"],
        # what the plan views' coordinates are (the captions of the HTML report say it)
        plan=lambda w: plan_kind(w.track),
    script:
        "../scripts/figures.py"


rule report:
    input:
        # a study with several tracks is a network: its summary page first (docs/network.md)
        # (named net_runs, net_indices, ...: none for a one-track study)
        unpack(lambda wildcards: NETWORK_FILES),
        runs=expand(f"{RESULTS}/{{track}}/runs.nc", track=TRACKS),
        indices=expand(f"{RESULTS}/{{track}}/indices.nc", track=TRACKS),
        field=expand(f"{RESULTS}/{{track}}/field.nc", track=TRACKS),
        track_files=expand(f"{RESULTS}/{{track}}/track.nc", track=TRACKS),
        # the figures of every track of a one-track study; of a network, those of the lines
        # the ranking puts in its top and of report.lines (figure_tracks: common.smk)
        figures=lambda wildcards: expand(
            f"{REPORTS}/{NAME}/{{track}}-{{fig}}.png",
            track=figure_tracks(),
            fig=FIGURES + FIELD_FIGURES,
        ),
        levels=stopping_decisions,
    output:
        report=f"{REPORTS}/{NAME}.md",
        scenarios=SCENARIO_FIGURES,
        lines=LINE_PAGES,
    log:
        f"{LOGS}/report.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        # the rest of the configuration comes from the files' provenance (indices.nc)
        study=NAME,
        svg=STUDY["figures"]["svg"],
        tracks=TRACKS,
        track_entries=STUDY["tracks"],
        irregularity=TRACK_IRREGULARITY,
        scenarios=SCENARIO_PAIRS,
        track_options=STUDY["track_options"],
        max_n=STUDY["sampling"].get("max_n"),
    script:
        "../scripts/report.py"


rule conclusions:
    input:
        report=f"{REPORTS}/{NAME}.md",
    output:
        html=report(
            f"{REPORTS}/{NAME}/conclusions.html",
            caption="../report/conclusions.rst",
            category="Conclusions",
            labels={"study": NAME},
        ),
    log:
        f"{LOGS}/conclusions.log",
    localrule: True
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=500,
        runtime=2,
    script:
        "../scripts/conclusions.py"


# a study with several tracks is a network (docs/network.md): its answers per run, their
# indices, the ranking of its hot spots by curve, one GeoJSON of all lines and the map; a
# checkpoint: its lines.csv says which lines get figures (figure_tracks, common.smk)
checkpoint network:
    input:
        runs=expand(f"{RESULTS}/{{track}}/runs.nc", track=TRACKS),
        field=expand(f"{RESULTS}/{{track}}/field.nc", track=TRACKS),
        samples=f"{RESULTS}/samples.nc",
    output:
        runs=f"{RESULTS}/network/runs.nc",
        indices=f"{RESULTS}/network/indices.nc",
        indices_csv=f"{RESULTS}/network/indices.csv",
        hotspots=f"{RESULTS}/network/hotspots.csv",
        hotspots_md=f"{RESULTS}/network/hotspots.md",
        lines=f"{RESULTS}/network/lines.csv",
        geojson=f"{RESULTS}/network/segments.geojson",
        map=report(
            f"{RESULTS}/network/map.png",
            caption="../report/network.rst",
            category="Network",
            labels={"figure": "network map"},
        ),
    log:
        f"{LOGS}/network.log",
    conda:
        "../envs/railslosh.yaml"
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        tracks=list(TRACKS),
        lines=TRACK_LINE,
        origins=TRACK_ORIGIN,
        analysis=STUDY["analysis"],
        field=STUDY["field"],
    script:
        "../scripts/network.py"
