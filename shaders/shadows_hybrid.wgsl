// Shadows pass (shared/shadows.wgsl) with the hybrid root finder.

#import shared/shadows.wgsl
#import shared/hybrid.wgsl

