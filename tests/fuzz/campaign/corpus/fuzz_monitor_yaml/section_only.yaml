model: truth
bound: {with_forces: true, transient_ms: 2000}
inertia_uncertainty: auto
chatter: {enabled: false}
