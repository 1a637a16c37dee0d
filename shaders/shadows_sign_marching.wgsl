// Shadows pass (shared/shadows.wgsl) with the sign marching root finder.

#import shared/shadows.wgsl
#import shared/sign_marching.wgsl

