// Shadows pass (shared/shadows.wgsl) with the bezier subdivision root finder.

#import shared/shadows.wgsl
#import shared/bezier_subdivision.wgsl

